# A command runner that runs `mogaslam run` as an external program: the whole command path (template, process,
# map file, metrics, failure handling, timeout kill) with nothing but this package installed.
#   mogaslam worker --runners examples/runners/local_mogaslam_run.yaml
# then submit a study with `runner: {name: mogaslam_cli}`.
runners:
  mogaslam_cli:
    kind: command
    command: [mogaslam, run, --world, roboticslab, --mode, noisy, --odometry, kobuki, --seed, "{seed}",
              --param, "Mem/RehearsalSimilarity={param[Mem/RehearsalSimilarity]}",
              --param, "Kp/MaxDepth={param[Kp/MaxDepth]}",
              --param, "Vis/MinInliers={param[Vis/MinInliers]}", --out, "{out}"]
    map: "{out}/map.yaml"
    # the thesis's eta averages the run's local maps: `mogaslam run` writes it to metrics.json
    eta_from_log: {file: "{out}/metrics.json", pattern: '"eta": (?P<eta>[0-9.e-]+)'}
    timeout_s: 120
