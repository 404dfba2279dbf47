#pragma once
// The streams on Tether's wire: which IDL type each carries, its topic name and its QoS.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <dds/dds.h>

#include "common/clock.hpp"
#include "protocol/idl/tether.h"

namespace tether {

enum class Stream {
  kTarget,
  kWrench,
  kStatus,
  kState,
  kCommand,
  kControl,
  kControlRequest,
  kEstop,
  kJoints,
  kObserved,         // robot_server -> observers (RobotObservation)
  kOperatorRendered  // operator_station -> observers (OperatorRendered)
};

/// The wire protocol's version (tether.idl WIRE_VERSION).
inline constexpr std::uint32_t kWireVersion = tether_WIRE_VERSION;

/// True for the streams whose types changed with the wire version (target, wrench): their names
/// carry it, so that peers of different versions never exchange samples of mismatched types.
bool streamCarriesWireVersion(Stream stream);

/// The stream's name without a version: "target", "wrench", "status", "state", "command",
/// "control" (ControlGrant), "control_request" (ControlRequest), "estop" (EmergencyStop), "joints"
/// (RobotJoints), "observed" (RobotObservation), "operator_rendered" (OperatorRendered). For
/// target and wrench it is the name wire version 1 used.
const char* streamBaseName(Stream stream);

/// The <stream> part of the topic name: the base name, with "_v<kWireVersion>" for the streams
/// that carry the wire version ("target_v3", "wrench_v3", "status", ...).
const char* streamName(Stream stream);

/// "tether/<robot>/<stream>". Throws std::invalid_argument naming the robot when it is empty or
/// holds anything but letters, digits and '_'.
std::string topicName(std::string_view robot, Stream stream);

/// A topic of a stream that carries the wire version, and the version its name says.
struct TopicWireVersion {
  Stream stream = Stream::kTarget;
  std::uint32_t version = 0;
};
/// The inverse of topicName() for the streams that carry the wire version, any version:
/// "tether/<robot>/target" is version 1, "tether/<robot>/target_v<N>" version N. nullopt for
/// every other topic (another robot's, another stream's, a malformed version).
std::optional<TopicWireVersion> topicWireVersion(std::string_view robot, std::string_view topic);

/// QoS of one stream, the same on the writer and the reader side.
struct StreamQos {
  bool reliable = false;
  bool transient_local = false;
  int depth = 1;        // keep-last depth
  TimeNs deadline = 0;  // 0: none
  TimeNs lease = 0;     // automatic liveliness lease; 0: infinite
  // Resource limits (0: unlimited): what a reader may hold however many writers send, so that no
  // peer can grow it. A keyed stream's max_instances bounds its instances (keys): a peer writing
  // ever new keys is refused beyond it (counted as rejected samples).
  int max_samples = 0;
  int max_instances = 0;
  int max_samples_per_instance = 0;
};

/// The control requests (one per operator_id) and e-stops (one per source) a reader holds at most.
inline constexpr int kMaxControlInstances = 64;

/// A periodic stream: best effort, keep-last 1, deadline of deadline_periods periods, automatic
/// liveliness with the given lease (a silent or dead peer is noticed within it).
StreamQos periodicQos(TimeNs period, int deadline_periods = 10, TimeNs lease = 250'000'000);
/// Status and configuration: reliable, transient-local, keep-last 1 (a late joiner gets the
/// latest).
StreamQos statusQos();
/// Control requests, grants and e-stops: reliable, transient-local, keep-last 1 per instance, at
/// most kMaxControlInstances instances.
StreamQos controlQos();
/// The observer streams (observed, operator_rendered): best effort, keep-last 1, no deadline or
/// lease (nothing in the control loop waits for them), and resource limits of one sample in one
/// instance (the types have no key): a reader holds one sample whatever its peers send.
StreamQos observerQos();
/// The default for each stream (target 1 kHz, wrench 400 Hz, state and command 1 kHz, status,
/// control, joints: status QoS; observed and operator_rendered: observer QoS).
StreamQos defaultQos(Stream stream);

/// Compile-time link from an IDL type to its descriptor and stream.
template <typename T>
struct StreamTraits;

template <>
struct StreamTraits<tether_TeleopTarget> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_TeleopTarget_desc; }
  static constexpr Stream kStream = Stream::kTarget;
};
template <>
struct StreamTraits<tether_WrenchFeedback> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_WrenchFeedback_desc; }
  static constexpr Stream kStream = Stream::kWrench;
};
template <>
struct StreamTraits<tether_RobotStatus> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_RobotStatus_desc; }
  static constexpr Stream kStream = Stream::kStatus;
};
template <>
struct StreamTraits<tether_RobotState> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_RobotState_desc; }
  static constexpr Stream kStream = Stream::kState;
};
template <>
struct StreamTraits<tether_JointCommand> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_JointCommand_desc; }
  static constexpr Stream kStream = Stream::kCommand;
};
template <>
struct StreamTraits<tether_ControlGrant> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_ControlGrant_desc; }
  static constexpr Stream kStream = Stream::kControl;
};
template <>
struct StreamTraits<tether_EmergencyStop> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_EmergencyStop_desc; }
  static constexpr Stream kStream = Stream::kEstop;
};
template <>
struct StreamTraits<tether_ControlRequest> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_ControlRequest_desc; }
  static constexpr Stream kStream = Stream::kControlRequest;
};

template <>
struct StreamTraits<tether_RobotJoints> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_RobotJoints_desc; }
  static constexpr Stream kStream = Stream::kJoints;
};
template <>
struct StreamTraits<tether_RobotObservation> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_RobotObservation_desc; }
  static constexpr Stream kStream = Stream::kObserved;
};
template <>
struct StreamTraits<tether_OperatorRendered> {
  static const dds_topic_descriptor_t* descriptor() { return &tether_OperatorRendered_desc; }
  static constexpr Stream kStream = Stream::kOperatorRendered;
};

}  // namespace tether
