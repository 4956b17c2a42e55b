# Tuning for your building, judged against your own map. Derive the world from a map your robot saved, then let
# the study minimise how far the run's map departs from that map (aligned on the run's path): walls it draws
# that your map lacks (source_error) and walls of your map it misses (source_missed). A candidate whose map
# knows less than 80 % of the area the defaults' map knows is infeasible, so a robot that gets stuck never wins.
#
#   mkdir -p worlds && mogaslam world from-map my_map.yaml --out worlds/my_building.yaml
#   mogaslam up --worlds worlds                      # the workers find worlds/my_building.yaml
#   mogaslam submit examples/my_building.yaml --watch && mogaslam verify STUDY_ID
#
# (e.g. my_map.yaml: the raw TurtleBot3 office map in ../shared/data/real-maps/tb3_office_raw.yaml.) A building's
# run explores until no frontier is left (12 s wall for the raw office's, at d39631b on the 2-core development
# machine): this study of 36 runs took 175 s on two workers, so keep it small.
name: my building (setup 3, DR, agreement with my map)
setup: 3
ranking: dr
objectives: [source_error, source_missed]
min_coverage_fraction: 0.8
paired: true
population: 6
generations: 3
seed: 11
runner:
  name: simulator
  simulator: {world: my_building, odometry: kobuki}
evaluation_timeout_s: 900
retries: 2
