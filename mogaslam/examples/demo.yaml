# The demo study: thesis setup 3 (noisy runs, everyone re-evaluated each generation), Dominance Rank, on a
# real-Kobuki simulated TurtleBot2 in the RoboticsLab. Small enough for ~2 minutes on 2 cores.
name: demo (setup 3, DR)
setup: 3
ranking: dr
objectives: [n_c, n_e, eta]
population: 20
generations: 30
seed: 7
runner:
  name: simulator
  simulator: {world: roboticslab, odometry: kobuki}
evaluation_timeout_s: 120
retries: 2
