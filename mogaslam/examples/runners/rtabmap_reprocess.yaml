# Thesis setup 1 (section 6.3.1) with the real RTAB-Map: every candidate reprocesses one recorded database,
#   rtabmap-reprocess [-g2] --Mem/RehearsalSimilarity v --Kp/MaxDepth v --Vis/MinInliers v input.db output.db
# and its 2D grid is measured. Binaries and database live on this machine only.
runners:
  reprocess:
    kind: rtabmap
    database: /data/rtabmap/default.db
    reprocess: /usr/bin/rtabmap-reprocess
    export: /usr/bin/rtabmap-export
    map_source: g2          # g2: output_map.pgm (0/89/178, no YAML); export: rtabmap-export --map (0.23.1+)
    resolution_m: 0.05      # Grid/CellSize, since a g2 map carries no YAML
    timeout_s: 900
