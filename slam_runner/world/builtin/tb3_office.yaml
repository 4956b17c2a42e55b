# A world derived from an occupancy map by `mogaslam world from-map` (slam_runner/world_from_map.py
# gives the rule). Coordinates are the source map's. Edit freely: wall_lines are outlines (closed) or
# polylines of [x, y] points, objects are boxes; textures say how many visual features a surface has.
name: tb3_office
description: Derived by mogaslam world from-map (tolerance 0.05 m)
source_map: maps/tb3_office_raw.yaml
time_cap_s: 1150.0
start: [-0.25, 2.4, 0.0]
textures:
  wall: {features_per_m2: 20.0}
  unseen: {features_per_m2: 6.0}
  furniture: {features_per_m2: 45.0}
wall_lines:
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.825, 4.575], [0.925, 4.575]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.675, 4.575], [0.775, 4.575]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.775, 4.575], [-1.675, 4.525], [-1.625, 4.625], [-1.675, 4.675]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.725, 4.475], [-1.625, 4.475]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [2.725, 4.125], [2.775, 4.075], [2.825, 4.175], [2.775, 4.225]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.625, 3.775], [3.775, 3.725], [3.975, 3.925], [3.825, 3.975]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.525, 3.575], [6.625, 3.375], [6.925, 3.425], [7.025, 3.525], [6.975, 3.675], [6.825, 3.525], [6.625, 3.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.875, 3.325], [6.975, 3.325]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.775, 3.275], [6.925, 3.275]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.575, 3.275], [6.675, 3.225], [6.925, 3.375], [6.775, 3.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.025, 3.275], [4.125, 3.275]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.875, 3.225], [3.875, 3.425], [3.675, 3.625], [3.575, 3.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.675, 3.225], [6.825, 3.225]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.875, 3.225], [3.975, 3.225]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.525, 3.175], [6.725, 3.175]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.025, 3.025], [7.125, 3.025]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.425, 2.925], [6.525, 2.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.675, 2.875], [6.775, 2.875]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.475, 2.875], [6.575, 2.875]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.425, 2.825], [6.525, 2.825]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.875, 2.775], [-3.775, 2.775]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.775, 2.725], [-3.625, 2.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.975, 2.175], [8.075, 2.175]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.675, 2.075], [7.025, 2.175], [7.025, 2.075], [7.125, 2.125], [7.125, 2.425], [6.975, 2.575], [6.925, 2.525], [6.975, 2.675],
      [7.125, 2.775], [7.125, 2.925], [7.025, 3.025], [6.975, 2.975], [7.075, 3.075], [7.025, 3.175], [6.725, 2.925], [6.825, 2.875],
      [6.575, 2.725], [6.725, 2.475], [6.725, 2.225], [6.625, 2.175]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.825, 2.075], [6.975, 2.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.275, 1.975], [-3.175, 1.975]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.625, 1.875], [6.725, 1.875]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.975, 1.825], [8.075, 1.825]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.975, 1.725], [8.075, 1.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.975, 1.575], [8.075, 1.575]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.025, 1.525], [8.125, 1.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.375, 1.375], [8.375, 1.575]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.525, 1.225], [6.625, 1.225]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.425, 1.225], [6.475, 1.175], [6.525, 1.275], [6.475, 1.325]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.775, 1.075], [6.925, 1.075], [7.175, 1.325], [7.025, 1.725], [7.225, 1.875], [7.175, 2.125], [6.925, 2.025], [6.625, 2.025],
      [6.775, 1.825], [6.575, 1.575], [6.575, 1.275]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.525, 0.375], [-3.425, 0.275], [-3.375, 0.325], [-3.425, 0.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.475, 0.225], [-3.375, 0.225]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.525, 0.175], [-3.425, 0.175]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.475, 0.075], [-3.425, 0.025], [-3.375, 0.125], [-3.425, 0.175]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.475, -0.025], [-3.375, -0.025]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.475, -0.175], [-3.375, -0.175]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.475, -0.325], [-3.375, -0.325]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.425, -0.525], [-3.325, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.225, -1.125], [8.325, -1.125]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.225, -1.625], [-3.225, -1.275]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.125, -1.975], [-3.075, -2.025], [-3.025, -1.925], [-3.075, -1.875]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.225, -2.125], [-3.125, -2.075], [-3.175, -1.875], [-3.275, -1.925]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.125, -2.475], [8.275, -2.425], [8.225, -2.025], [7.925, -2.125]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.775, -2.425], [-3.575, -2.475], [-3.175, -2.375], [-3.125, -2.175], [-3.725, -2.175]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.825, -2.475], [-3.725, -2.475]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.125, -3.175], [7.175, -3.225], [7.225, -3.125], [7.175, -3.075]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.125, -3.325], [7.175, -3.375], [7.225, -3.275], [7.175, -3.225]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.775, -5.075], [-3.625, -5.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.225, -5.325], [7.325, -5.325]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.225, -5.425], [7.325, -5.425]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.225, -5.575], [7.275, -5.625], [7.325, -5.525], [7.275, -5.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.175, -5.625], [7.275, -5.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.225, -5.725], [7.325, -5.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.525, -5.925], [8.625, -5.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.225, -5.925], [8.325, -5.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.875, -6.975], [-3.775, -6.975]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.525, -7.125], [8.625, -7.125]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.425, -8.025], [-3.325, -8.025]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.575, -8.125], [-3.325, -8.125], [-3.425, -8.025]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.475, -8.575], [8.575, -8.575]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.025, -8.625], [4.125, -8.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.875, -8.625], [3.975, -8.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.775, -8.625], [3.875, -8.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.675, -8.625], [3.775, -8.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [2.375, -8.775], [2.475, -8.775]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.625, -8.875], [5.725, -8.875]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.525, -8.925], [6.625, -8.925]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.225, -9.225], [-3.175, -9.275], [-3.125, -9.175], [-3.175, -9.125]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-3.075, -9.275], [-1.875, -9.275], [-1.875, -9.175], [-1.725, -9.075], [-1.725, -8.875], [-1.725, -9.225], [-1.575, -9.325], [1.975, -9.275],
      [2.025, -8.725], [3.325, -8.725], [3.525, -8.575], [4.025, -8.525], [4.175, -8.625], [4.175, -9.225], [4.675, -9.275], [5.075, -9.175],
      [4.975, -8.575], [5.225, -8.475], [5.675, -8.525], [5.675, -9.225], [6.525, -9.225], [6.575, -9.075], [6.475, -8.575], [6.625, -8.475],
      [7.125, -8.425], [7.225, -9.075], [7.375, -9.225], [7.975, -9.125], [7.925, -8.525], [8.175, -8.525], [8.225, -8.625], [8.275, -8.525],
      [8.525, -8.525], [8.775, -8.675], [8.875, -8.575], [8.775, -7.725], [8.025, -7.825], [7.625, -7.775], [7.325, -7.875], [7.225, -7.725],
      [7.225, -7.175], [8.575, -7.075], [8.725, -7.175], [8.825, -7.075], [8.775, -5.975], [8.675, -5.875], [8.575, -5.975], [7.175, -5.925],
      [7.175, -4.675], [8.725, -4.625], [8.725, -3.575], [8.625, -3.475], [7.125, -3.575], [7.175, -2.425], [7.275, -2.775], [7.175, -2.825],
      [7.375, -2.975], [8.675, -2.875], [8.625, -2.675], [7.425, -2.775], [7.325, -2.525], [7.775, -2.625], [7.775, -2.425], [7.975, -2.575],
      [8.075, -2.525], [7.825, -2.025], [7.725, -2.125], [7.525, -2.025], [7.525, -1.625], [7.825, -1.675], [7.875, -1.575], [7.975, -1.675],
      [8.125, -1.675], [8.225, -1.525], [8.175, -1.325], [7.975, -1.325], [8.225, -1.225], [8.225, -1.075], [8.025, -0.825], [8.125, -0.525],
      [7.825, -0.425], [8.025, -0.375], [8.075, 0.025], [7.725, 0.125], [8.025, 0.075], [8.125, 0.175], [8.175, 0.425], [8.425, 0.325],
      [8.575, 0.375], [8.525, 0.875], [8.425, 0.775], [8.125, 0.925], [7.875, 0.625], [8.025, 0.975], [7.725, 1.175], [7.875, 1.125],
      [8.325, 1.425], [8.275, 1.525], [7.925, 1.525], [7.975, 2.275], [8.025, 2.225], [8.125, 2.425], [8.025, 2.525], [8.125, 2.525],
      [8.125, 2.675], [8.275, 2.875], [8.275, 3.125], [8.425, 3.375], [8.325, 3.475], [7.775, 3.625], [7.375, 3.625], [7.275, 3.525],
      [7.225, 1.925], [7.325, 1.875], [7.025, 1.775], [7.075, 1.475], [7.175, 1.375], [7.125, 1.175], [6.875, 0.975], [6.625, 1.025],
      [6.375, 1.275], [6.375, 1.375], [6.425, 1.325], [6.575, 1.425], [6.525, 1.625], [6.675, 1.775], [6.675, 2.475], [6.575, 2.475],
      [6.575, 2.325], [6.575, 2.725], [6.425, 2.825], [6.425, 3.075], [6.575, 3.125], [6.575, 3.525], [6.475, 3.575], [6.475, 3.775],
      [6.525, 3.725], [6.925, 3.925], [7.075, 4.125], [6.475, 4.925], [6.025, 4.925], [5.925, 4.825], [5.625, 4.875], [4.175, 4.725],
      [4.125, 4.225], [4.225, 3.625], [4.125, 3.575], [4.125, 3.375], [4.175, 3.325], [4.275, 3.425], [4.175, 3.175], [3.825, 3.125],
      [3.525, 3.525], [3.675, 3.725], [3.475, 3.875], [3.425, 3.825], [3.425, 3.975], [3.675, 4.225], [3.625, 4.525], [3.775, 4.575],
      [3.725, 4.725], [3.425, 4.675], [3.325, 4.525], [3.275, 4.175], [3.125, 4.225], [2.925, 4.025], [2.975, 3.975], [2.725, 4.075],
      [2.775, 4.225], [2.625, 4.625], [1.325, 4.525], [0.425, 4.525], [0.625, 4.525], [0.625, 4.625], [-0.575, 4.625], [-0.575, 4.425],
      [-0.675, 4.325], [-0.575, 3.875], [-0.875, 4.125], [-1.125, 3.875], [-0.925, 4.125], [-1.175, 4.425], [-1.075, 4.375], [-1.025, 4.525],
      [-1.575, 4.625], [-1.675, 4.525], [-1.375, 3.925], [-1.825, 4.575], [-0.275, 6.425], [-0.425, 6.525], [-4.075, 6.525], [-4.375, 6.175],
      [-2.525, 4.625], [-3.825, 4.525], [-3.825, 2.875], [-3.725, 2.775], [-2.525, 2.475], [-2.575, 2.225], [-2.775, 2.225], [-3.725, 2.575],
      [-3.825, 2.525], [-3.775, 2.175], [-3.425, 2.125], [-3.275, 2.225], [-3.175, 2.075], [-3.125, 2.125], [-3.075, 1.625], [-3.375, 1.525],
      [-3.325, -1.125], [-3.225, -1.275], [-3.175, -1.175], [-3.175, -1.725], [-3.075, -1.825], [-2.975, -1.675], [-2.975, -2.025], [-3.125, -2.125],
      [-3.125, -2.425], [-3.025, -2.475], [-2.975, -2.375], [-2.925, -3.325], [-3.025, -3.175], [-3.725, -3.175], [-3.725, -4.975], [-3.625, -5.075],
      [-3.775, -5.225], [-3.775, -7.775], [-3.475, -7.875], [-3.575, -7.925], [-3.525, -7.975], [-3.375, -7.975], [-3.325, -7.825], [-3.375, -8.575],
      [-3.425, -8.325], [-3.475, -8.475], [-3.525, -8.425], [-3.725, -8.675], [-3.125, -8.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [1.325, -9.375], [1.425, -9.375]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-0.375, -9.375], [-0.275, -9.375]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-0.775, -9.375], [-0.675, -9.375]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [8.775, -8.675], [8.575, -8.575], [8.525, -8.625], [8.425, -8.525], [8.225, -8.625], [8.025, -8.575], [7.975, -9.225], [7.325, -9.225],
      [7.225, -9.075], [7.125, -8.525], [6.825, -8.475], [6.525, -8.575], [6.525, -8.825], [6.625, -8.925], [6.575, -9.225], [5.725, -9.275],
      [5.625, -9.175], [5.725, -9.075], [5.625, -8.875], [5.675, -8.575], [5.225, -8.525], [5.025, -8.625], [5.125, -9.275], [4.175, -9.275],
      [4.175, -8.675], [3.725, -8.675], [3.575, -8.575], [3.475, -8.725], [2.525, -8.725], [2.425, -8.825], [2.125, -8.725], [2.025, -8.825],
      [2.025, -9.325], [1.475, -9.325], [1.375, -9.425], [1.275, -9.325], [0.775, -9.325], [0.625, -9.425], [0.475, -9.325], [-0.075, -9.325],
      [-0.075, -9.425], [-0.325, -9.425], [-0.525, -9.325], [-0.725, -9.425], [-0.925, -9.325], [-1.575, -9.375], [-1.675, -9.275], [-1.825, -9.375],
      [-1.975, -9.275], [-2.075, -9.375], [-3.125, -9.375], [-3.225, -9.225], [-3.125, -8.925], [-3.275, -8.775], [-3.725, -8.775], [-3.725, -8.675],
      [-3.425, -8.325], [-3.575, -8.125], [-3.475, -8.025], [-3.825, -7.725], [-3.875, -7.025], [-3.775, -6.875], [-3.775, -3.125], [-3.025, -3.125],
      [-2.975, -2.525], [-3.175, -2.375], [-3.775, -2.525], [-3.825, -2.475], [-3.725, -2.375], [-3.725, -2.175], [-3.325, -2.225], [-3.275, -1.925],
      [-3.125, -1.925], [-3.075, -1.825], [-3.225, -1.725], [-3.325, -1.425], [-3.325, -0.725], [-3.425, -0.525], [-3.375, -0.425], [-3.475, -0.325],
      [-3.425, 0.025], [-3.525, 0.175], [-3.425, 0.275], [-3.525, 0.375], [-3.325, 0.575], [-3.375, 1.525], [-3.125, 1.675], [-3.125, 1.925],
      [-3.275, 1.975], [-3.225, 2.075], [-3.325, 2.175], [-3.775, 2.175], [-3.875, 2.525], [-3.725, 2.575], [-2.725, 2.225], [-2.575, 2.275],
      [-2.575, 2.425], [-3.475, 2.725], [-3.725, 2.675], [-3.875, 2.775], [-3.825, 3.325], [-3.925, 3.925], [-3.925, 4.575], [-2.825, 4.675],
      [-2.675, 4.625], [-2.625, 4.725], [-4.375, 6.175], [-4.125, 6.525], [-0.325, 6.525], [-0.275, 6.425], [-1.675, 4.725], [-1.625, 4.625],
      [-1.125, 4.625], [-1.025, 4.525], [-1.075, 4.375], [-0.675, 4.025], [-0.575, 4.625], [0.825, 4.675], [1.025, 4.575], [1.775, 4.575],
      [2.075, 4.675], [2.625, 4.675], [2.725, 4.275], [2.875, 4.125], [3.125, 4.325], [3.275, 4.225], [3.325, 4.525], [3.475, 4.725],
      [3.775, 4.725], [3.775, 4.575], [3.625, 4.325], [3.675, 4.225], [3.425, 3.925], [3.625, 3.775], [3.825, 3.975], [4.025, 4.025],
      [3.675, 3.675], [3.975, 3.225], [4.125, 3.375], [4.175, 3.625], [4.175, 4.775], [5.975, 4.875], [6.425, 4.975], [7.075, 4.125],
      [6.925, 3.925], [6.475, 3.675], [7.025, 3.625], [6.925, 3.425], [6.975, 3.325], [6.575, 3.125], [6.475, 2.975], [6.675, 2.875],
      [7.025, 3.175], [7.125, 3.075], [7.125, 2.775], [6.975, 2.675], [6.975, 2.575], [7.125, 2.425], [7.175, 2.175], [7.225, 3.375],
      [7.375, 3.625], [7.775, 3.625], [8.325, 3.475], [8.425, 3.375], [8.075, 2.475], [8.125, 2.425], [8.025, 2.225], [8.025, 1.625],
      [8.225, 1.475], [8.375, 1.575], [8.475, 1.525], [8.375, 1.375], [8.325, 1.425], [7.925, 1.125], [8.125, 0.925], [8.425, 0.825],
      [8.575, 0.875], [8.625, 0.425], [8.525, 0.325], [8.175, 0.325], [7.975, -0.425], [8.125, -0.475], [8.025, -0.825], [8.325, -1.125],
      [8.225, -1.275], [8.275, -1.525], [8.125, -1.675], [7.575, -1.675], [7.675, -2.075], [8.275, -2.075], [8.275, -2.425], [8.075, -2.575],
      [7.875, -2.475], [7.775, -2.625], [7.425, -2.525], [7.375, -2.625], [7.475, -2.775], [8.625, -2.675], [8.725, -2.775], [8.625, -2.925],
      [7.225, -2.925], [7.175, -3.475], [8.675, -3.475], [8.725, -4.275], [8.825, -4.625], [8.725, -4.725], [7.275, -4.675], [7.225, -5.225],
      [7.325, -5.325], [7.325, -5.725], [7.225, -5.925], [8.775, -5.925], [8.875, -7.075], [8.725, -7.175], [7.325, -7.175], [7.275, -7.775],
      [8.025, -7.825], [8.775, -7.725], [8.875, -8.025], [8.875, -8.575]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.575, -7.275], [-1.275, -7.225], [-1.175, -7.075], [-1.225, -6.725], [-1.475, -6.575], [-1.875, -6.825], [-1.825, -7.075]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.325, -7.275], [-1.675, -7.275], [-1.825, -7.125], [-1.875, -6.775], [-1.775, -6.625], [-1.575, -6.525], [-1.225, -6.725], [-1.125, -7.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: unseen, points: [
      [2.475, -5.675], [2.475, -5.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: unseen, points: [
      [-0.375, -5.275], [-0.375, -5.175]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.375, -3.625], [5.475, -3.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.125, -3.625], [5.225, -3.625]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.425, -4.325], [5.525, -4.125], [5.525, -3.725], [5.325, -3.575], [5.175, -3.775]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.425, -4.325], [5.525, -4.325]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.225, -4.625], [5.525, -4.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.875, -4.925], [5.875, -4.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.925, -4.925], [6.025, -4.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.825, -4.975], [5.975, -4.975]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.925, -5.075], [5.825, -5.025], [5.825, -4.825], [5.575, -4.675], [5.025, -4.675], [5.125, -4.675], [5.175, -4.575], [5.425, -4.575],
      [5.525, -4.475], [5.275, -4.075], [5.225, -3.825], [5.075, -3.775], [5.075, -3.525], [5.925, -3.525], [5.525, -3.575], [5.525, -4.625],
      [5.875, -4.725], [5.875, -4.425], [5.875, -4.625], [6.025, -4.625], [5.925, -4.675], [6.075, -4.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.775, -0.425], [4.875, -0.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.675, -0.425], [4.775, -0.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.425, -0.425], [4.525, -0.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.075, -0.475], [5.175, -0.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.625, -0.475], [3.725, -0.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.025, -0.525], [5.125, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [1.125, -0.525], [1.225, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.975, -0.525], [1.075, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.875, -0.525], [0.975, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.725, -0.525], [0.825, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.625, -0.525], [0.725, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.425, -0.525], [0.625, -0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.075, -0.575], [5.175, -0.575]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [1.475, -0.575], [1.575, -0.575]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [1.375, -0.575], [1.425, -0.625], [1.475, -0.525], [1.425, -0.475]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [1.225, -0.575], [1.275, -0.625], [1.325, -0.525], [1.275, -0.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.425, -1.475], [0.525, -1.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.425, -1.575], [0.525, -1.575]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.475, -1.675], [0.575, -1.675]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.425, -1.725], [0.525, -1.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.475, -1.875], [0.575, -1.875]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.125, -1.925], [5.225, -1.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.125, -1.975], [3.225, -1.975]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [1.025, -1.975], [1.125, -1.975]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.125, -2.025], [5.225, -2.025]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.875, -2.025], [4.975, -2.025]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [5.075, -2.075], [5.175, -2.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.925, -2.075], [5.025, -2.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [3.275, -2.075], [3.375, -2.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.175, -2.125], [4.275, -2.125]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [0.525, -1.925], [0.775, -1.925], [0.975, -2.025], [1.075, -1.925], [1.525, -1.925], [1.625, -2.075], [1.975, -2.075], [2.025, -2.225],
      [2.075, -2.125], [2.175, -2.275], [2.425, -2.175], [2.475, -1.925], [3.175, -1.925], [3.175, -2.025], [3.275, -2.075], [3.375, -1.925],
      [3.875, -1.975], [4.125, -1.875], [4.275, -2.075], [4.425, -1.875], [4.775, -1.875], [4.875, -2.025], [4.975, -1.975], [5.025, -2.075],
      [5.225, -1.825], [5.125, -1.025], [5.175, -0.825], [5.025, -0.525], [5.075, -0.425], [4.925, -0.375], [4.825, -0.475], [4.475, -0.475],
      [4.375, -0.375], [3.775, -0.425], [3.675, -0.525], [3.575, -0.425], [2.475, -0.575], [1.625, -0.525], [1.525, -0.625], [1.275, -0.625],
      [1.125, -0.525], [0.625, -0.525], [0.425, -0.675], [0.525, -1.475], [0.475, -1.525], [0.575, -1.675]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [2.025, -2.275], [2.075, -2.325], [2.125, -2.225], [2.075, -2.175]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-0.225, -2.425], [-0.275, -2.025], [0.375, -2.025], [0.475, -1.925], [0.425, -0.425], [5.275, -0.325], [5.225, -1.675], [5.325, -1.875],
      [5.625, -1.825], [5.625, -2.225], [5.625, -1.975], [5.525, -1.875], [5.275, -1.875], [5.275, -2.175], [5.175, -2.075], [5.125, -2.175],
      [5.025, -2.075], [4.975, -2.225], [4.725, -2.125], [4.925, -2.125], [4.775, -1.975], [4.775, -1.875], [4.575, -1.875], [4.525, -2.025],
      [4.475, -1.925], [4.375, -1.925], [4.325, -2.075], [4.425, -2.275], [4.175, -2.225], [4.125, -1.925], [3.875, -1.975], [3.975, -2.025],
      [3.925, -2.225], [3.825, -1.925], [3.375, -1.925], [3.325, -1.975], [3.425, -2.175], [3.325, -2.225], [3.075, -1.925], [2.675, -1.925],
      [2.475, -2.025], [2.525, -2.275], [2.025, -2.375], [1.825, -2.325], [1.925, -2.275], [1.875, -2.125], [1.575, -2.125], [1.625, -2.075],
      [1.525, -1.975], [-0.075, -2.075], [-0.175, -2.025]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 1.475], [-1.675, 1.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 1.125], [-1.575, 1.125]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.925], [-1.575, 0.925]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.725], [-1.575, 0.725]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.625], [-1.575, 0.625]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.525], [-1.575, 0.525]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.425], [-1.575, 0.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.275], [-1.575, 0.275]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, 0.125], [-1.575, 0.125]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.875, -0.075], [-1.775, -0.075]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.875, -0.375], [-1.775, -0.375]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-1.675, -1.325], [-1.525, -1.325]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-2.025, -1.525], [-1.725, -1.525], [-1.575, -1.175], [-1.575, 0.025], [-1.675, 0.125], [-1.625, 1.425], [-1.775, 1.725], [-1.925, 1.625],
      [-1.825, 0.125], [-1.875, 0.025], [-1.775, -0.075], [-1.875, -0.275], [-1.775, -0.375], [-1.925, -0.725], [-1.925, -0.925], [-2.125, -1.175]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-2.175, -1.675], [-2.075, -1.725], [-1.625, -1.625], [-2.075, -1.575]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [-2.125, -1.775], [-2.225, -1.475], [-2.125, -1.575], [-2.075, -1.525], [-2.125, -1.175], [-1.925, -0.925], [-1.825, -0.525], [-1.825, -0.175],
      [-1.925, -0.125], [-1.825, -0.025], [-1.925, 0.075], [-1.875, 0.025], [-1.825, 0.125], [-1.975, 0.275], [-2.225, 0.275], [-1.875, 0.325],
      [-1.925, 1.725], [-2.225, 1.875], [-1.575, 1.725], [-1.525, -1.325], [-1.625, -1.425], [-1.575, -1.675], [-1.925, -1.675]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.275, -0.375], [7.375, -0.375]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.225, -0.425], [7.325, -0.425]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.225, -0.675], [7.225, -0.425]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [7.325, -0.825], [7.575, -0.775], [7.675, -0.575], [7.575, -0.325], [7.475, -0.325], [7.325, -0.475]]}
  - {closed: false, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.925, -0.925], [7.025, -0.925]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.925, -1.075], [6.975, -1.125], [7.075, -1.025], [6.975, -0.975]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [6.925, -1.375], [6.925, -0.875], [7.125, -0.875], [7.225, -0.775], [7.125, -0.625], [7.175, -0.425], [7.375, -0.275], [7.625, -0.325],
      [7.675, -0.575], [7.575, -0.825], [7.375, -0.775], [7.325, -0.925], [7.125, -0.975], [6.925, -1.225], [7.275, -1.225], [7.325, -1.325]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.825, 1.825], [4.975, 1.925], [4.925, 2.225], [4.725, 2.125], [4.725, 1.925]]}
  - {closed: true, thickness_m: 0.04, height_m: 2.5, texture: wall, points: [
      [4.675, 1.725], [4.675, 2.025], [4.575, 2.125], [4.625, 2.225], [5.075, 2.325], [4.975, 2.175], [4.975, 1.925], [5.175, 1.775]]}
objects:
  - {at: [-2.075, -9.0], height_m: 0.75, kind: box, name: blob 1, size_m: [0.29, 0.04], texture: furniture, yaw_deg: -90.0}
  - {at: [0.237, -8.838], height_m: 0.75, kind: box, name: blob 2, size_m: [0.075, 0.111], texture: furniture, yaw_deg: -45.0}
  - {at: [-2.65, -8.725], height_m: 0.75, kind: box, name: blob 3, size_m: [0.04, 0.19], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.825, -7.65], height_m: 0.75, kind: box, name: blob 4, size_m: [0.39, 0.34], texture: furniture, yaw_deg: -90.0}
  - {at: [2.45, -7.5], height_m: 0.75, kind: box, name: blob 5, size_m: [0.09, 0.09], texture: furniture, yaw_deg: -90.0}
  - {at: [2.95, -7.5], height_m: 0.75, kind: box, name: blob 6, size_m: [0.09, 0.09], texture: furniture, yaw_deg: -90.0}
  - {at: [-3.375, -7.225], height_m: 0.75, kind: box, name: blob 7, size_m: [0.14, 0.04], texture: furniture, yaw_deg: -90.0}
  - {at: [-3.39, -7.051], height_m: 0.75, kind: box, name: blob 8, size_m: [0.4, 0.169], texture: furniture, yaw_deg: -31.0}
  - {at: [1.4, -6.925], height_m: 0.75, kind: box, name: blob 9, size_m: [0.5, 0.358], texture: furniture, yaw_deg: -45.0}
  - {at: [4.575, -7.05], height_m: 0.75, kind: box, name: blob 10, size_m: [0.09, 0.14], texture: furniture, yaw_deg: -90.0}
  - {at: [4.653, -6.716], height_m: 0.75, kind: box, name: blob 11, size_m: [0.551, 0.467], texture: furniture, yaw_deg: -21.8}
  - {at: [0.0, -6.925], height_m: 0.75, kind: box, name: blob 12, size_m: [0.04, 0.19], texture: furniture, yaw_deg: -90.0}
  - {at: [3.03, -6.615], height_m: 0.75, kind: box, name: blob 13, size_m: [0.264, 0.241], texture: furniture, yaw_deg: -26.6}
  - {at: [7.7, -6.55], height_m: 0.75, kind: box, name: blob 14, size_m: [0.09, 0.09], texture: furniture, yaw_deg: -90.0}
  - {at: [-3.55, -6.45], height_m: 0.75, kind: box, name: blob 15, size_m: [0.09, 0.19], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.95, -6.2], height_m: 0.75, kind: box, name: blob 16, size_m: [0.09, 0.29], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.468, -6.06], height_m: 0.75, kind: box, name: blob 17, size_m: [0.251, 0.555], texture: furniture, yaw_deg: -38.7}
  - {at: [2.15, -6.05], height_m: 0.75, kind: box, name: blob 18, size_m: [0.29, 0.29], texture: furniture, yaw_deg: -90.0}
  - {at: [2.55, -6.025], height_m: 0.75, kind: box, name: blob 19, size_m: [0.34, 0.29], texture: furniture, yaw_deg: -90.0}
  - {at: [5.6, -6.125], height_m: 0.75, kind: box, name: blob 20, size_m: [0.14, 0.29], texture: furniture, yaw_deg: -90.0}
  - {at: [5.125, -6.075], height_m: 0.75, kind: box, name: blob 21, size_m: [0.14, 0.24], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.675, -5.975], height_m: 0.75, kind: box, name: blob 22, size_m: [0.111, 0.111], texture: furniture, yaw_deg: -45.0}
  - {at: [1.81, -5.855], height_m: 0.75, kind: box, name: blob 23, size_m: [0.27, 0.4], texture: furniture, yaw_deg: -53.1}
  - {at: [3.025, -5.525], height_m: 0.75, kind: box, name: blob 24, size_m: [0.44, 0.24], texture: furniture, yaw_deg: -90.0}
  - {at: [-1.34, -5.43], height_m: 0.75, kind: box, name: blob 25, size_m: [0.152, 0.107], texture: furniture, yaw_deg: -26.6}
  - {at: [4.875, -5.35], height_m: 0.75, kind: box, name: blob 26, size_m: [0.29, 0.34], texture: furniture, yaw_deg: -90.0}
  - {at: [6.125, -5.375], height_m: 0.75, kind: box, name: blob 27, size_m: [0.24, 0.14], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.125, -5.325], height_m: 0.75, kind: box, name: blob 28, size_m: [0.24, 0.34], texture: furniture, yaw_deg: -90.0}
  - {at: [6.425, -5.25], height_m: 0.75, kind: box, name: blob 29, size_m: [0.174, 0.107], texture: furniture, yaw_deg: -63.4}
  - {at: [-3.2, -5.15], height_m: 0.75, kind: box, name: blob 30, size_m: [0.19, 0.19], texture: furniture, yaw_deg: -90.0}
  - {at: [-3.425, -5.025], height_m: 0.75, kind: box, name: blob 31, size_m: [0.14, 0.04], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.825, -4.925], height_m: 0.75, kind: box, name: blob 32, size_m: [0.14, 0.24], texture: furniture, yaw_deg: -90.0}
  - {at: [2.168, -4.872], height_m: 0.75, kind: box, name: blob 33, size_m: [0.214, 0.198], texture: furniture, yaw_deg: -18.4}
  - {at: [2.55, -4.9], height_m: 0.75, kind: box, name: blob 34, size_m: [0.19, 0.29], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.475, -4.9], height_m: 0.75, kind: box, name: blob 35, size_m: [0.09, 0.24], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.65, -4.75], height_m: 0.75, kind: box, name: blob 36, size_m: [0.09, 0.09], texture: furniture, yaw_deg: -90.0}
  - {at: [0.095, -4.247], height_m: 0.75, kind: box, name: blob 37, size_m: [0.418, 0.254], texture: furniture, yaw_deg: -80.5}
  - {at: [1.79, -4.355], height_m: 0.75, kind: box, name: blob 38, size_m: [0.152, 0.129], texture: furniture, yaw_deg: -63.4}
  - {at: [7.6, -4.1], height_m: 0.75, kind: box, name: blob 39, size_m: [0.09, 0.09], texture: furniture, yaw_deg: -90.0}
  - {at: [-1.365, -4.005], height_m: 0.75, kind: box, name: blob 40, size_m: [0.308, 0.129], texture: furniture, yaw_deg: -26.6}
  - {at: [3.075, -3.9], height_m: 0.75, kind: box, name: blob 41, size_m: [0.29, 0.34], texture: furniture, yaw_deg: -90.0}
  - {at: [-0.775, -3.35], height_m: 0.75, kind: box, name: blob 42, size_m: [0.217, 0.287], texture: furniture, yaw_deg: -45.0}
  - {at: [1.94, -3.305], height_m: 0.75, kind: box, name: blob 43, size_m: [0.331, 0.219], texture: furniture, yaw_deg: -63.4}
  - {at: [7.558, -2.362], height_m: 0.75, kind: box, name: blob 44, size_m: [0.109, 0.248], texture: furniture, yaw_deg: -56.3}
  - {at: [3.788, -2.313], height_m: 0.75, kind: box, name: blob 45, size_m: [0.111, 0.146], texture: furniture, yaw_deg: -45.0}
  - {at: [0.975, -2.225], height_m: 0.75, kind: box, name: blob 46, size_m: [0.24, 0.04], texture: furniture, yaw_deg: -90.0}
  - {at: [5.636, 1.318], height_m: 0.75, kind: box, name: blob 47, size_m: [0.494, 0.554], texture: furniture, yaw_deg: -31.0}
  - {at: [6.15, 2.775], height_m: 0.75, kind: box, name: blob 48, size_m: [0.44, 0.39], texture: furniture, yaw_deg: -90.0}
  - {at: [5.175, 2.775], height_m: 0.75, kind: box, name: blob 49, size_m: [0.34, 0.34], texture: furniture, yaw_deg: -90.0}
  - {at: [-3.475, 3.15], height_m: 0.75, kind: box, name: blob 50, size_m: [0.358, 0.358], texture: furniture, yaw_deg: -45.0}
  - {at: [3.398, 3.714], height_m: 0.75, kind: box, name: blob 51, size_m: [0.29, 0.13], texture: furniture, yaw_deg: -36.9}
  - {at: [-3.7, 3.75], height_m: 0.75, kind: box, name: blob 52, size_m: [0.09, 0.09], texture: furniture, yaw_deg: -90.0}
  - {at: [3.15, 3.975], height_m: 0.75, kind: box, name: blob 53, size_m: [0.14, 0.09], texture: furniture, yaw_deg: -90.0}
