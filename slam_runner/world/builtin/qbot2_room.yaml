# The thesis's QBot2 validation room (section 6.5, Figure 50): 3.96 m x 3.96 m with two wooden tables, a
# wooden bookshelf, a wooden chest of drawers, a metal pedestal, four dining chairs and a cylindrical jar.
# Painted walls offer few features. The layout is plausible, not measured.
name: qbot2_room
description: Thesis QBot2 room (3.96 m x 3.96 m, painted walls) with home furniture
interior_m: [3.96, 3.96]
walls: {thickness_m: 0.12, height_m: 2.4, texture: paint}
start: [1.98, 1.6, 90.0]
textures:
  paint: {features_per_m2: 8}
  wood: {features_per_m2: 45}
  books: {features_per_m2: 140, strength: 1.3}
  fabric: {features_per_m2: 30}
  metal: {features_per_m2: 10}
  ceramic: {features_per_m2: 40}
objects:
  - {kind: table, name: table 1, at: [0.8, 3.4], size_m: [1.2, 0.75], texture: wood}
  - {kind: table, name: table 2, at: [3.3, 2.3], yaw_deg: 90, size_m: [1.2, 0.75], texture: wood}
  - {kind: box, name: bookshelf, at: [0.17, 1.5], yaw_deg: 90, size_m: [0.8, 0.3], height_m: 1.8, texture: books}
  - {kind: box, name: chest of drawers, at: [2.2, 3.72], size_m: [0.8, 0.45], height_m: 1.0, texture: wood}
  - {kind: cylinder, name: metal pedestal, at: [3.5, 0.5], radius_m: 0.15, height_m: 0.9, texture: metal}
  - {kind: chair, name: chair 1, at: [0.5, 2.75], size_m: [0.45, 0.45], texture: fabric}
  - {kind: chair, name: chair 2, at: [1.2, 2.75], size_m: [0.45, 0.45], texture: fabric}
  - {kind: chair, name: chair 3, at: [2.75, 2.0], yaw_deg: -90, size_m: [0.45, 0.45], texture: fabric}
  - {kind: chair, name: chair 4, at: [2.75, 2.7], yaw_deg: -90, size_m: [0.45, 0.45], texture: fabric}
  - {kind: cylinder, name: jar, at: [1.0, 0.4], radius_m: 0.12, height_m: 0.5, texture: ceramic}
