"""mogaslam: multi-objective genetic tuning of SLAM parameters. The command line lives in `mogaslam.cli`."""
