# A held-out world for bench/calibrate.py, written for it and never tuned on: a 7.5 m x 5 m open-plan office
# split by a 3.6 m partition, so the robot's exploration runs a loop around it and comes back to places it saw
# from the other side. Plaster walls with a poster strip and a whiteboard, desks, a filing cabinet, a
# pinboard-covered partition, a plant. Not a measured room.
name: office_partition
description: Held-out office (7.5 m x 5 m, plaster walls, central partition)
interior_m: [7.5, 5.0]
walls: {thickness_m: 0.12, height_m: 2.7, texture: plaster}
start: [1.2, 1.2, 0.0]
textures:
  plaster: {features_per_m2: 6}
  posters: {features_per_m2: 110, strength: 1.2}
  whiteboard: {features_per_m2: 4}
  pinboard: {features_per_m2: 60}
  laminate: {features_per_m2: 25}
  metal: {features_per_m2: 12}
  leaves: {features_per_m2: 90}
objects:
  - {kind: box, name: partition, at: [3.9, 2.5], size_m: [3.6, 0.1], height_m: 1.6, texture: pinboard}
  - {kind: box, name: poster strip, at: [2.2, 4.97], size_m: [2.4, 0.04], height_m: 1.9, texture: posters}
  - {kind: box, name: whiteboard, at: [7.47, 2.5], yaw_deg: 90, size_m: [1.8, 0.04], height_m: 2.0, texture: whiteboard}
  - {kind: table, name: desk 1, at: [3.0, 0.4], size_m: [1.4, 0.7], texture: laminate}
  - {kind: table, name: desk 2, at: [5.2, 0.4], size_m: [1.4, 0.7], texture: laminate}
  - {kind: table, name: desk 3, at: [4.6, 4.6], size_m: [1.4, 0.7], texture: laminate}
  - {kind: box, name: filing cabinet, at: [0.3, 4.2], size_m: [0.5, 0.6], height_m: 1.3, texture: metal}
  - {kind: chair, name: chair 1, at: [3.0, 1.05], yaw_deg: 180, texture: laminate}
  - {kind: chair, name: chair 2, at: [4.6, 3.95], texture: laminate}
  - {kind: cylinder, name: plant, at: [6.9, 4.4], radius_m: 0.25, height_m: 1.2, texture: leaves}
