# The thesis's 'RoboticsLab' (section 6.1, Figure 29): a 6 m x 6 m room with 15 cm brick walls 2.5 m high,
# three long wooden tables, a cafe table, two wooden bookshelves, a wooden case, a cardboard box and a second
# TurtleBot2. The thesis gives no coordinates; this is a plausible layout. x east, y north, metres, the
# interior spans [0, 6] x [0, 6]; yaw_deg turns an object counter-clockwise.
name: roboticslab
description: Thesis RoboticsLab (6 m x 6 m, brick walls) with lab furniture
interior_m: [6.0, 6.0]
walls: {thickness_m: 0.15, height_m: 2.5, texture: brick}
start: [3.0, 2.6, 0.0]
textures:
  brick: {features_per_m2: 22, tile_m: 0.9}       # periodic: most words repeat every tile
  wood: {features_per_m2: 45}
  books: {features_per_m2: 140, strength: 1.3}    # spines: dense, high-contrast corners
  cardboard: {features_per_m2: 35}
  turtlebot: {features_per_m2: 70}
objects:
  - {kind: table, name: long table 1, at: [1.25, 5.45], size_m: [1.8, 0.7], texture: wood}
  - {kind: table, name: long table 2, at: [3.35, 5.45], size_m: [1.8, 0.7], texture: wood}
  - {kind: table, name: long table 3, at: [5.45, 3.3], yaw_deg: 90, size_m: [1.8, 0.7], texture: wood}
  - {kind: round_table, name: cafe table, at: [1.4, 1.3], radius_m: 0.4, texture: wood}
  - {kind: box, name: bookshelf 1, at: [0.18, 2.6], yaw_deg: 90, size_m: [0.9, 0.3], height_m: 1.8, texture: books}
  - {kind: box, name: bookshelf 2, at: [0.18, 3.8], yaw_deg: 90, size_m: [0.9, 0.3], height_m: 1.8, texture: books}
  - {kind: box, name: wooden case, at: [4.6, 0.3], size_m: [0.8, 0.5], height_m: 0.9, texture: wood}
  - {kind: box, name: cardboard box, at: [3.2, 0.45], yaw_deg: 15, size_m: [0.4, 0.4], height_m: 0.4, texture: cardboard}
  - {kind: cylinder, name: second turtlebot, at: [4.4, 4.3], radius_m: 0.177, height_m: 0.42, texture: turtlebot}
