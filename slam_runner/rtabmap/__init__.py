"""Real RTAB-Map behind the simulated robot: where it is installed, the bridge process that runs
`rtabmap::Rtabmap` on the simulated Kinect's frames, and the back-end the closed loop drives through it."""
