# Thesis setup 2 with DC (section 6.3, Table 12: population 50, 60 generations): deterministic runs, only children evaluated.
# Each method starts from its own population (its own seed), as in the thesis.
name: thesis setup 2 DC
setup: 2
ranking: dc
objectives: [n_c, n_e, eta]
population: 50
generations: 60
switch_every: 5
seed: 21
paired: false         # the thesis: each candidate on a seed of its own
runner:
  name: simulator
  simulator: {world: roboticslab, odometry: gazebo, recording_seed: 21}
evaluation_timeout_s: 600
retries: 2
