# A world where loop closure decides the map (the search issue's repeated-structure world): a 6 m x 6 m room
# with plain plaster walls and three pairs of identical furniture, each pair's twins 0.9 m apart along a wall —
# two bookshelves on the west wall, two poster-covered cabinets on the north wall, two (smaller) bookshelves on
# the east wall — and a table in the middle. The twins share one layout (the same words at the same local
# places), the walls and floor give little context, and a view close enough to show one twin shows neither its
# sibling nor much else: RTAB-Map then registers one twin against the other (0.9 m along the wall, hundreds of
# inliers) and, with Kobuki odometry's variance, the graph absorbs the offset under `RGBD/OptimizeMaxError`.
# Not a measured room; measured with real RTAB-Map 0.23.8 — see docs/calibration.md.
name: twin_shelves
description: 6 m x 6 m room, plaster walls, three pairs of identical furniture 0.9 m apart, a central table
interior_m: [6.0, 6.0]
walls: {thickness_m: 0.15, height_m: 2.5, texture: plaster}
start: [3.0, 2.6, 0.0]
textures:
  plaster: {features_per_m2: 6}
  books: {features_per_m2: 140, strength: 1.3}
  posters: {features_per_m2: 110, strength: 1.2}
  wood: {features_per_m2: 45}
objects:
  - {kind: box, name: west shelf 1, at: [0.18, 2.4], yaw_deg: 90, size_m: [0.7, 0.3], height_m: 1.8, texture: books}
  - {kind: box, name: west shelf 2, at: [0.18, 3.3], yaw_deg: 90, size_m: [0.7, 0.3], height_m: 1.8, texture: books}
  - {kind: box, name: north cabinet 1, at: [2.45, 5.8], yaw_deg: 180, size_m: [0.7, 0.35], height_m: 1.3, texture: posters}
  - {kind: box, name: north cabinet 2, at: [3.35, 5.8], yaw_deg: 180, size_m: [0.7, 0.35], height_m: 1.3, texture: posters}
  - {kind: box, name: east shelf 1, at: [5.82, 2.4], yaw_deg: -90, size_m: [0.8, 0.3], height_m: 1.5, texture: books}
  - {kind: box, name: east shelf 2, at: [5.82, 3.3], yaw_deg: -90, size_m: [0.8, 0.3], height_m: 1.5, texture: books}
  - {kind: table, name: table, at: [3.0, 4.0], size_m: [1.6, 0.8], texture: wood}
