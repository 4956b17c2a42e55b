# The demo study with real RTAB-Map 0.23.8 making every map: thesis setup 3 (noisy runs, everyone re-evaluated
# each generation), Dominance Rank, the simulated TurtleBot2 with real-Kobuki odometry in the RoboticsLab. Needs
# `mogaslam rtabmap install` on the workers' machines (they then offer the `rtabmap_sim` runner by themselves).
# ~2 s per evaluation: 620 evaluations take ~12 minutes on 2 cores.
name: demo on real RTAB-Map (setup 3, DR)
setup: 3
ranking: dr
objectives: [n_c, n_e, eta]
population: 20
generations: 30
seed: 7
runner:
  name: rtabmap_sim
  simulator: {world: roboticslab, odometry: kobuki}
evaluation_timeout_s: 300
retries: 2
