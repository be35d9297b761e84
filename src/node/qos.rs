//! The QoS of the node's endpoints: reliable volatile keep-last for
//! publishers and subscriptions, and a user's `qos_overrides` entry on top.

use std::time::Duration;

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::QosProfile;

use crate::params::qos::{self, QosOverride};

/// How long a full reliable writer waits for room before the sample is
/// dropped: a little, and only on the publishing thread (never the
/// physics thread, which hands outputs over through a queue it never
/// waits on).
const FULL_WRITER_WAIT: Duration = Duration::from_millis(20);

/// A publisher's QoS: reliable, volatile, the last `depth` samples.
pub fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(FULL_WRITER_WAIT))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// A subscription's QoS: reliable, volatile, the last `depth` samples.
pub fn subscription(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// A service's request and reply QoS.
pub fn service() -> QosProfile {
    reliable(10).reliability_reliable(WhenFull::DEFAULT)
}

/// `base` with the policies a `qos_overrides` entry sets.
pub fn overridden(base: QosProfile, o: Option<&QosOverride>) -> QosProfile {
    let Some(o) = o else { return base };
    let mut q = base;
    let depth = o.depth.or(match q.history {
        History::KeepLast { depth } => Some(depth),
        History::KeepAll => None,
    });
    match (o.history, depth) {
        (Some(qos::History::KeepAll), _) => q = q.history(History::KeepAll),
        (_, Some(depth)) => q = q.history(History::KeepLast { depth }),
        (_, None) => {}
    }
    match o.reliability {
        Some(qos::Reliability::Reliable) => {
            q = q.reliability_reliable(WhenFull::Wait(FULL_WRITER_WAIT))
        }
        Some(qos::Reliability::BestEffort) => q = q.reliability_best_effort(),
        None => {}
    }
    match o.durability {
        Some(qos::Durability::Volatile) => q = q.durability(Durability::Volatile),
        Some(qos::Durability::TransientLocal) => q = q.durability(Durability::TransientLocal),
        None => {}
    }
    q
}
