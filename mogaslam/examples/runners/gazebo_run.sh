#!/usr/bin/env bash
# One thesis-style mapping run in Gazebo (Tables 10 and 11), for the `gazebo_vm` runner. Not verified here (no ROS
# on our build machines): read it as the pipeline to adapt. Arguments: OUT_DIR SEED then --Name value pairs.
set -euo pipefail
out=$1; seed=$2; shift 2
rtabmap_args="--delete_db_on_start $*"          # e.g. --Vis/MinInliers 12 --Kp/MaxDepth 3.5 ...
trap 'kill 0' EXIT                               # everything started here dies with the run
roslaunch turtlebot_gazebo turtlebot_world.launch world_file:="$WORLD_FILE" gui:=false &
sleep 15
roslaunch rtabmap_ros demo_turtlebot_mapping.launch simulation:=true args:="$rtabmap_args" \
  database_path:="$out/rtabmap.db" > "$out/rtabmap.log" 2>&1 &
sleep 10
# explore_lite never exits by itself: wait for its "Exploration stopped." line
roslaunch explore_lite explore.launch 2>&1 | tee "$out/explore.log" | grep -m1 "Exploration stopped" || true
rosrun map_server map_saver -f "$out/map" map:=grid_map
