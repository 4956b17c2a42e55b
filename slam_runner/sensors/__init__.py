"""What the robot is and senses: the platform and its odometry, the scan, visual features, Kinect images, the frame."""
