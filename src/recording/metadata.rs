//! What rosbag2 reads about a bag besides its messages: the `offered_qos_profiles` of each
//! channel and the bag's `metadata.yaml` (version 9, as ROS 2 Jazzy writes it), which a
//! recording carries in its `rosbag2` metadata record as `serialized_metadata`.

use super::ROS_DISTRO;

/// `offered_qos_profiles` of every channel: reliable, volatile, keep last 10, no deadline,
/// lifespan or lease (rosbag2's "infinite" durations), in version 9's words.
pub const QOS: &str = "- history: keep_last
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
";

/// The YAML of `metadata.yaml` for one MCAP file `file` whose messages span `duration`
/// nanoseconds from `start`; `topics` are (name, type, message count).
pub fn bag_metadata(
    file: &str,
    start: u64,
    duration: u64,
    messages: u64,
    topics: &[(&str, &str, u64)],
) -> String {
    let mut y = String::from("rosbag2_bagfile_information:\n  version: 9\n");
    y += "  storage_identifier: mcap\n";
    y += &format!("  duration:\n    nanoseconds: {duration}\n");
    y += &format!("  starting_time:\n    nanoseconds_since_epoch: {start}\n");
    y += &format!("  message_count: {messages}\n  topics_with_message_count:\n");
    for (name, type_name, count) in topics {
        y += &format!(
            "    - topic_metadata:\n        name: {}\n        type: {type_name}\n        \
             serialization_format: cdr\n        offered_qos_profiles:\n",
            quoted(name)
        );
        for line in QOS.lines() {
            y += &format!("          {line}\n");
        }
        y += "        type_description_hash: \"\"\n";
        y += &format!("      message_count: {count}\n");
    }
    y += "  compression_format: \"\"\n  compression_mode: \"\"\n";
    y += &format!("  relative_file_paths:\n    - {}\n", quoted(file));
    y += &format!(
        "  files:\n    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: \
         {start}\n      duration:\n        nanoseconds: {duration}\n      message_count: \
         {messages}\n",
        quoted(file)
    );
    y += &format!("  custom_data: ~\n  ros_distro: {ROS_DISTRO}\n");
    y
}

/// A YAML double-quoted scalar (JSON strings are YAML).
fn quoted(s: &str) -> String {
    serde_json::to_string(s).expect("strings serialise")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_and_counts_are_listed_in_order() {
        let y = bag_metadata("a b.mcap", 5, 10, 3, &[("/x", "std_msgs/msg/String", 3)]);
        assert!(y.starts_with("rosbag2_bagfile_information:\n  version: 9\n"));
        assert!(y.contains("        name: \"/x\"\n        type: std_msgs/msg/String\n"));
        assert!(y.contains("          - history: keep_last\n"));
        assert!(y.contains("      message_count: 3\n"));
        assert!(y.contains("    - path: \"a b.mcap\"\n"));
        assert!(y.ends_with("  ros_distro: jazzy\n"));
    }
}
