# Tuning for a building, not a room: the built-in world tb3_office was derived from a map a real TurtleBot3 saved
# in an office (slam_runner/world/builtin/maps/tb3_office_raw.pgm) by
#   mogaslam world from-map slam_runner/world/builtin/maps/tb3_office_raw.yaml --out slam_runner/world/builtin/tb3_office.yaml
# Each run explores ~143 m² until no frontier is left (450-1100 simulated s; 15 s wall on one core for seed 1 at
# d39631b on the 2-core development machine), and its ground truth includes the agreement with the real map
# (ground_truth.source_map). Setup 2 (deterministic runs, only children evaluated) with Kobuki odometry:
# 20 + 10 x 20 = 220 evaluations, about half an hour on 2 workers (extrapolated from that run's time).
# For your own building, derive a world from your map into a worlds directory, start workers with
# `mogaslam worker --worlds DIR` (or `mogaslam up --worlds DIR`) and name it here: world: <file name>.
name: office DC (tb3_office, Kobuki)
setup: 2
ranking: dc
objectives: [n_c, n_e, eta]
population: 20
generations: 10
seed: 14
runner:
  name: simulator
  simulator: {world: tb3_office, odometry: kobuki}
evaluation_timeout_s: 600
retries: 2
