# The thesis's simulation VM (Tables 10 and 11): TurtleBot2 in Gazebo's RoboticsLab, rtabmap_ros
# demo_turtlebot_mapping, explore_lite; then map_saver. One evaluation = one full mapping run, driven by
# gazebo_run.sh beside this file (copy both to the VM and adjust the paths). NOT verified here: no ROS exists
# on our build machines.
#   mogaslam worker --runners gazebo_vm.yaml        (one worker per VM, as the thesis ran one run per VM)
runners:
  gazebo_vm:
    kind: command
    command: [/opt/mogaslam/gazebo_run.sh, "{out}", "{seed}", "{params}"]
    map: "{out}/map.yaml"
    timeout_s: 1800          # a run that never saves its map is killed with its whole process group
    workdir: /home/ros/mogaslam-runs
    env:
      ROS_MASTER_URI: http://localhost:11311
      TURTLEBOT_3D_SENSOR: kinect
      WORLD_FILE: /home/ros/worlds/RoboticsLab.world
    # η as the thesis read it: the mean over local maps of occupied / total cells in rtabmap's log
    eta_from_log:
      file: "{out}/rtabmap.log"
      pattern: 'occupied=(?P<occupied>\d+).*?cells=(?P<total>\d+)'   # adapt to your rtabmap_ros log lines
