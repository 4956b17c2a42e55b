# A real QBot2 / TurtleBot2 (thesis Table 22): Kobuki base, Kinect, rtabmap_ros demo_turtlebot_mapping and
# explore_lite on the robot's laptop. A robot is a scarce worker: `robot: true` runs one evaluation at a time on
# this machine, and `mogaslam worker --runners qbot2_robot.yaml --confirm` asks a person to put the robot back at
# its start pose before each run. Not verified here: no robot or ROS on our build machines.
runners:
  qbot2:
    kind: command
    command: [/opt/mogaslam/robot_run.sh, "{out}", "{params}"]   # minimal.launch, mapping, explore, map_saver
    map: "{out}/map.yaml"
    timeout_s: 1200
    robot: true
    env:
      TURTLEBOT_3D_SENSOR: kinect
