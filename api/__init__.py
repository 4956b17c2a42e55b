"""The HTTP service: owns study state in Redis and runs the controller that drives studies through rq."""
