rosbag2_bagfile_information:
  version: 9
  storage_identifier: "mcap"
  duration:
    nanoseconds: 1266666673
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  message_count: 85
  topics_with_message_count:
    - topic_metadata:
        name: "/state_estimation"
        type: "nav_msgs/msg/Odometry"
        serialization_format: "cdr"
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: ""
      message_count: 64
    - topic_metadata:
        name: "/registered_scan"
        type: "sensor_msgs/msg/PointCloud2"
        serialization_format: "cdr"
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: ""
      message_count: 20
    - topic_metadata:
        name: "/goal_point"
        type: "geometry_msgs/msg/PointStamped"
        serialization_format: "cdr"
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: ""
      message_count: 1
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - "lab_mini_0.mcap"
  files:
    - path: "lab_mini_0.mcap"
      starting_time:
        nanoseconds_since_epoch: 1700000000000000000
      duration:
        nanoseconds: 1266666673
      message_count: 85
  custom_data: ~
  ros_distro: ""
