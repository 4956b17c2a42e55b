# The demo study: thesis setup 3 (noisy runs, everyone re-evaluated each generation), Dominance Rank, on a
# real-Kobuki simulated TurtleBot2 in the RoboticsLab. Small enough for a few minutes on 2 cores.
#
# It minimises the truth the simulator knows — the robot's path error (ATE) and the share of the map's walls that
# are not true walls — rather than the thesis's proxies (n_c, n_e, η: examples/setup*.yaml), which prefer a map
# that sees less. Every candidate of a generation runs on the same seed (paired), and `mogaslam demo` ends by
# verifying the recommendation against the defaults on 20 seeds the study never used.
name: demo (setup 3, DR, truth objectives)
setup: 3
ranking: dr
objectives: [ate, occupied_error]
paired: true
population: 20
generations: 30
seed: 7
runner:
  name: simulator
  simulator: {world: roboticslab, odometry: kobuki}
evaluation_timeout_s: 120
retries: 2
