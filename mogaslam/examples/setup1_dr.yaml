# Thesis setup 1 with DR (section 6.3, Table 12: population 50, 60 generations): one fixed recording replayed per candidate (rtabmap-reprocess), n_c and n_e only.
# Each method starts from its own population (its own seed), as in the thesis.
name: thesis setup 1 DR
setup: 1
ranking: dr
objectives: [n_c, n_e]
population: 50
generations: 60
switch_every: 5
seed: 12
paired: false         # the thesis: each candidate on a seed of its own
runner:
  name: simulator
  simulator: {world: roboticslab, odometry: gazebo, recording_seed: 12}
evaluation_timeout_s: 600
retries: 2
