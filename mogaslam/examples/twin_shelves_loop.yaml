# Tune the loop-closure parameters where loop closure decides the map: the built-in `twin_shelves` world (three
# pairs of identical furniture 0.9 m apart), real RTAB-Map 0.23.8 with real-Kobuki odometry, thesis setup 3 with
# racing, minimising the truth (path error and wall error) on maps that keep at least 70 % of the defaults'
# coverage. With the launch's values about one run in four there takes one twin for the other and breaks its map.
# The study bench/tuning.py runs as "dr-racing" (study seed 0); `mogaslam verify` then checks its pick on held-out
# seeds. Needs `mogaslam rtabmap install` on the workers' machines; ~150 evaluations, 10–20 minutes on 2 cores.
name: loop closure in twin_shelves (real RTAB-Map, setup 3, DR + racing)
space: rtabmap-loop
setup: 3
ranking: dr
objectives: [ate, occupied_error]
constraints: [{measure: coverage_loss, max: 0.3}]
population: 5
generations: 5
racing: {min_runs: 2, max_runs: 4, alpha: 0.1}
seed: 0
runner:
  name: rtabmap_sim
  simulator: {world: twin_shelves, odometry: kobuki}
evaluation_timeout_s: 300
retries: 2
