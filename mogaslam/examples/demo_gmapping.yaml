# A demo-size study with real GMapping making every map: thesis setup 3 (noisy runs, everyone re-evaluated each
# generation), Dominance Rank on the truth (ATE, occupied error), the simulated TurtleBot3 with real odometry
# drift in the QBot2 room. Needs `mogaslam gmapping install` on the workers' machines (they then offer the
# `gmapping_sim` runner by themselves).
name: demo on real GMapping (setup 3, DR)
setup: 3
ranking: dr
space: gmapping
objectives: [ate, occupied_error]
population: 6
generations: 3
seed: 7
paired: true
runner:
  name: gmapping_sim
  simulator: {world: qbot2_room, odometry: real, time_cap_s: 60}
evaluation_timeout_s: 300
retries: 1
