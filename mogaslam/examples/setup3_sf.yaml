# Thesis setup 3 with SF (section 6.3, Table 12: population 50, 350 generations): noisy runs, everyone re-evaluated every generation.
# Each method starts from its own population (its own seed), as in the thesis.
name: thesis setup 3 SF
setup: 3
ranking: sf
objectives: [n_c, n_e, eta]
population: 50
generations: 350
switch_every: 5
seed: 33
paired: false         # the thesis: each candidate on a seed of its own
runner:
  name: simulator
  simulator: {world: roboticslab, odometry: gazebo, recording_seed: 33}
evaluation_timeout_s: 600
retries: 2
