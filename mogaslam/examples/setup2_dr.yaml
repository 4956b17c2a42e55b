# Thesis setup 2 with DR (section 6.3, Table 12: population 50, 60 generations): deterministic runs, only children evaluated.
# Each method starts from its own population (its own seed), as in the thesis.
name: thesis setup 2 DR
setup: 2
ranking: dr
objectives: [n_c, n_e, eta]
population: 50
generations: 60
switch_every: 5
seed: 22
paired: false         # the thesis: each candidate on a seed of its own
runner:
  name: simulator
  simulator: {world: roboticslab, odometry: gazebo, recording_seed: 22}
evaluation_timeout_s: 600
retries: 2
