//! lifecycle_msgs, written out with their ROS definitions (comments
//! dropped): the state, transition and event messages and the request and
//! response of the services a managed (lifecycle) node serves
//! (`~/change_state`, `~/get_state`, `~/get_available_states`,
//! `~/get_available_transitions`, `~/get_transition_graph`).
//! `tests/suite/messages.rs` checks each against the installed package.

use serde::{Deserialize, Serialize};

/// `lifecycle_msgs/msg/State`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct State {
    pub id: u8,
    pub label: String,
}

impl State {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/msg/State";
    pub const DEFINITION: &'static str = "uint8 PRIMARY_STATE_UNKNOWN = 0\n\
        uint8 PRIMARY_STATE_UNCONFIGURED = 1\nuint8 PRIMARY_STATE_INACTIVE = 2\n\
        uint8 PRIMARY_STATE_ACTIVE = 3\nuint8 PRIMARY_STATE_FINALIZED = 4\n\
        uint8 TRANSITION_STATE_CONFIGURING = 10\nuint8 TRANSITION_STATE_CLEANINGUP = 11\n\
        uint8 TRANSITION_STATE_SHUTTINGDOWN = 12\nuint8 TRANSITION_STATE_ACTIVATING = 13\n\
        uint8 TRANSITION_STATE_DEACTIVATING = 14\nuint8 TRANSITION_STATE_ERRORPROCESSING = 15\n\
        uint8 id\nstring label\n";
}

/// `lifecycle_msgs/msg/Transition`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Transition {
    pub id: u8,
    pub label: String,
}

impl Transition {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/msg/Transition";
    pub const DEFINITION: &'static str = "uint8 TRANSITION_CREATE = 0\n\
        uint8 TRANSITION_CONFIGURE = 1\nuint8 TRANSITION_CLEANUP = 2\n\
        uint8 TRANSITION_ACTIVATE = 3\nuint8 TRANSITION_DEACTIVATE = 4\n\
        uint8 TRANSITION_UNCONFIGURED_SHUTDOWN  = 5\nuint8 TRANSITION_INACTIVE_SHUTDOWN = 6\n\
        uint8 TRANSITION_ACTIVE_SHUTDOWN = 7\nuint8 TRANSITION_DESTROY = 8\n\
        uint8 TRANSITION_ON_CONFIGURE_SUCCESS = 10\nuint8 TRANSITION_ON_CONFIGURE_FAILURE = 11\n\
        uint8 TRANSITION_ON_CONFIGURE_ERROR = 12\nuint8 TRANSITION_ON_CLEANUP_SUCCESS = 20\n\
        uint8 TRANSITION_ON_CLEANUP_FAILURE = 21\nuint8 TRANSITION_ON_CLEANUP_ERROR = 22\n\
        uint8 TRANSITION_ON_ACTIVATE_SUCCESS = 30\nuint8 TRANSITION_ON_ACTIVATE_FAILURE = 31\n\
        uint8 TRANSITION_ON_ACTIVATE_ERROR = 32\nuint8 TRANSITION_ON_DEACTIVATE_SUCCESS = 40\n\
        uint8 TRANSITION_ON_DEACTIVATE_FAILURE = 41\nuint8 TRANSITION_ON_DEACTIVATE_ERROR = 42\n\
        uint8 TRANSITION_ON_SHUTDOWN_SUCCESS = 50\nuint8 TRANSITION_ON_SHUTDOWN_FAILURE = 51\n\
        uint8 TRANSITION_ON_SHUTDOWN_ERROR = 52\nuint8 TRANSITION_ON_ERROR_SUCCESS = 60\n\
        uint8 TRANSITION_ON_ERROR_FAILURE = 61\nuint8 TRANSITION_ON_ERROR_ERROR = 62\n\
        uint8 TRANSITION_CALLBACK_SUCCESS = 97\nuint8 TRANSITION_CALLBACK_FAILURE = 98\n\
        uint8 TRANSITION_CALLBACK_ERROR = 99\nuint8 id\nstring label\n";
}

/// `lifecycle_msgs/msg/TransitionDescription`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TransitionDescription {
    pub transition: Transition,
    pub start_state: State,
    pub goal_state: State,
}

impl TransitionDescription {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/msg/TransitionDescription";
    pub const DEFINITION: &'static str =
        "Transition transition\nState start_state\nState goal_state\n";
}

/// `lifecycle_msgs/msg/TransitionEvent`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TransitionEvent {
    pub timestamp: u64,
    pub transition: Transition,
    pub start_state: State,
    pub goal_state: State,
}

impl TransitionEvent {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/msg/TransitionEvent";
    pub const DEFINITION: &'static str =
        "uint64 timestamp\nTransition transition\nState start_state\nState goal_state\n";
}

/// `lifecycle_msgs/srv/ChangeState` request.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ChangeStateRequest {
    pub transition: Transition,
}

impl ChangeStateRequest {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/srv/ChangeState_Request";
    pub const DEFINITION: &'static str = "Transition transition\n";
}

/// `lifecycle_msgs/srv/ChangeState` response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ChangeStateResponse {
    pub success: bool,
}

impl ChangeStateResponse {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/srv/ChangeState_Response";
    pub const DEFINITION: &'static str = "bool success\n";
}

/// The request of the four query services (empty: rosidl's placeholder
/// byte). Each service has its own type name; the bytes are the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EmptyRequest {
    pub structure_needs_at_least_one_member: u8,
}

impl EmptyRequest {
    pub const DEFINITION: &'static str = "uint8 structure_needs_at_least_one_member\n";
}

/// `lifecycle_msgs/srv/GetState` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetStateResponse {
    pub current_state: State,
}

impl GetStateResponse {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/srv/GetState_Response";
    pub const DEFINITION: &'static str = "State current_state\n";
}

/// `lifecycle_msgs/srv/GetAvailableStates` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetAvailableStatesResponse {
    pub available_states: Vec<State>,
}

impl GetAvailableStatesResponse {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/srv/GetAvailableStates_Response";
    pub const DEFINITION: &'static str = "State[] available_states\n";
}

/// `lifecycle_msgs/srv/GetAvailableTransitions` response (also the
/// transition graph's).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetAvailableTransitionsResponse {
    pub available_transitions: Vec<TransitionDescription>,
}

impl GetAvailableTransitionsResponse {
    pub const TYPE_NAME: &'static str = "lifecycle_msgs/srv/GetAvailableTransitions_Response";
    pub const DEFINITION: &'static str = "TransitionDescription[] available_transitions\n";
}

/// The services of a managed node, by full name.
pub const SERVICES: [&str; 4] = [
    "lifecycle_msgs/srv/ChangeState",
    "lifecycle_msgs/srv/GetState",
    "lifecycle_msgs/srv/GetAvailableStates",
    "lifecycle_msgs/srv/GetAvailableTransitions",
];

/// The definition of one of these types (a service's `_Request` /
/// `_Response` too) by its full name.
pub fn definition(type_name: &str) -> Option<&'static str> {
    Some(match type_name {
        State::TYPE_NAME => State::DEFINITION,
        Transition::TYPE_NAME => Transition::DEFINITION,
        TransitionDescription::TYPE_NAME => TransitionDescription::DEFINITION,
        TransitionEvent::TYPE_NAME => TransitionEvent::DEFINITION,
        ChangeStateRequest::TYPE_NAME => ChangeStateRequest::DEFINITION,
        ChangeStateResponse::TYPE_NAME => ChangeStateResponse::DEFINITION,
        "lifecycle_msgs/srv/GetState_Request"
        | "lifecycle_msgs/srv/GetAvailableStates_Request"
        | "lifecycle_msgs/srv/GetAvailableTransitions_Request" => EmptyRequest::DEFINITION,
        GetStateResponse::TYPE_NAME => GetStateResponse::DEFINITION,
        GetAvailableStatesResponse::TYPE_NAME => GetAvailableStatesResponse::DEFINITION,
        GetAvailableTransitionsResponse::TYPE_NAME => GetAvailableTransitionsResponse::DEFINITION,
        _ => return None,
    })
}
