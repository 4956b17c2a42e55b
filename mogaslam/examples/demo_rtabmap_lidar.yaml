# A demo-size study of real RTAB-Map on a TurtleBot3's LiDAR alone (introlab's turtlebot3_scan.launch.py: ICP on
# the scans, wheel odometry, no camera) in the office derived from a real TurtleBot3's map: thesis setup 3,
# Dominance Rank on the truth (ATE, occupied error), the map bound to cover at least half of what the world
# offers (without it, a set whose robot maps a corner and stops scores a tiny ATE). Space rtabmap-lidar: ICP's
# correspondences, proximity closures over merged scans (off in that launch: it closes no loop), node spacing,
# grid range. Needs `mogaslam rtabmap install` on the workers' machines (they then offer `rtabmap_sim`).
# Measured (b825d0d, `mogaslam up --workers 2` on the development machine): 36/36 evaluations in 3 min 14 s;
# `mogaslam verify ID` (20 held-out seeds, 3 min): ATE 12.4 against the defaults' 40.4 cm (-69 %, p = 9.5e-06),
# occupied error 0.244 against 0.557 (p = 9.5e-06), with a little less of the office covered in the 240 s
# (coverage loss 0.348 against 0.299, p = 0.036).
name: demo on real RTAB-Map, TurtleBot3 LiDAR (setup 3, DR)
setup: 3
ranking: dr
space: rtabmap-lidar
objectives: [ate, occupied_error]
constraints:
  - {measure: coverage_loss, max: 0.5}
population: 6
generations: 3
seed: 7
paired: true
runner:
  name: rtabmap_sim
  simulator: {world: tb3_office, platform: turtlebot3, odometry: real, time_cap_s: 240}
evaluation_timeout_s: 300
retries: 1
