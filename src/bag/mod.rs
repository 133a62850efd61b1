//! ROS 2 bags without ROS: rosbag2 directories and bare MCAP files read into one total
//! message order, CDR codecs for the messages Air-FAR consumes, and a deterministic writer.

pub mod error;
pub mod info;
pub mod mcap_file;
pub mod metadata;
pub mod msgs;
pub mod reader;
pub mod writer;

pub use error::{BagError, DecodeError, MessageAt};
pub use info::BagInfo;
pub use reader::{Bag, MessageRef, Topic};
pub use writer::{TopicId, Writer};
