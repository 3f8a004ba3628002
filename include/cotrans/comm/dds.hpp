// The DDS transport (Cyclone DDS, library cotrans_dds): a thin C++ layer over Cyclone's C API
// for the message types of idl/cotrans.idl (Prediction, MeasuredState, AgentStatus, Hello, Goal).
// The wire follows ROS 2's conventions (topics rt/..., types cotrans::msg::dds_::*_, XCDR1 little-
// endian CDR, final); docs/transport.md documents the topics, the QoS and the wire layout. It
// carries the paper's transmitted predictions (Section 4) where Assumption 2 does not hold.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "cotrans/agent/messages.hpp"
#include "cotrans/comm/dds_security.hpp"
#include "cotrans/comm/validation.hpp"

namespace cotrans {

/// The QoS of one topic (docs/transport.md, "QoS").
struct DdsQos {
  bool reliable = true;         ///< RELIABLE (else BEST_EFFORT)
  bool transient_local = true;  ///< TRANSIENT_LOCAL: a late joiner gets the last `depth` samples
  int depth = 32;               ///< KEEP_LAST history depth (writer and reader)
  double deadline_s = 0.0;      ///< DEADLINE period (0: none): a silent writer is reported
  double lease_s = 0.5;         ///< LIVELINESS AUTOMATIC lease (<= 0: infinite, ROS 2's default)
  /// DATA_REPRESENTATION: XCDR1 only (false), or XCDR1 and XCDR2 (a reader then accepts a writer
  /// of either; a writer uses XCDR1)
  bool xcdr2_too = false;
};

/// ROS 2's default QoS (rmw_qos_profile_default) as a DdsQos: RELIABLE, VOLATILE, KEEP_LAST 10,
/// no deadline, AUTOMATIC liveliness with an infinite lease; XCDR1 and XCDR2 accepted.
DdsQos ros2DefaultQos();

/// The Cyclone DDS configuration of a participant (XML, applied to its domain).
struct DdsConfig {
  int domain = 0;                                  ///< DDS domain id (each test its own)
  std::string interface = "lo";                    ///< network interface (an address or a name)
  std::vector<std::string> peers = {"127.0.0.1"};  ///< unicast discovery peers
  bool multicast = false;                          ///< multicast discovery (off: peers only)
  /// `--ros2`: the shipped config/cyclonedds-ros2.xml instead (interface, multicast and peers
  /// above ignored): Cyclone's default interface, multicast discovery where the interface has it,
  /// and unicast discovery on this host, so that a stock ROS 2 node sees the team
  bool ros2 = false;
  DdsSecurity security;  ///< DDS Security files of the participant (default: off)
};

/// The XML Cyclone reads for `c` (shared memory off, the given interface, unicast peers; with
/// `ros2` exactly the text of config/cyclonedds-ros2.xml).
std::string ddsConfigXml(const DdsConfig& c);

/// A domain participant; owns the domain it creates with its configuration.
class DdsParticipant {
 public:
  explicit DdsParticipant(const DdsConfig& config);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;
  std::int32_t handle() const { return participant_; }
  int domain() const { return domain_; }

 private:
  std::int32_t domain_entity_ = 0, participant_ = 0;
  int domain_ = 0;
};

/// A typed writer of T (Prediction, MeasuredState or AgentStatus) on topic `name` ("rt/..."
/// is prefixed as in ROS 2).
template <class T>
class DdsWriter {
 public:
  DdsWriter(DdsParticipant& p, const std::string& name, const DdsQos& qos);
  ~DdsWriter();
  DdsWriter(const DdsWriter&) = delete;
  DdsWriter& operator=(const DdsWriter&) = delete;
  void write(const T& msg);
  /// Readers currently matched (discovery).
  int matchedReaders() const;
  /// The topic's name on the wire ("rt/cotrans/prediction") and its type's name
  /// ("cotrans::msg::dds_::Prediction_").
  std::string topicName() const;
  std::string typeName() const;

 private:
  std::int32_t topic_ = 0, writer_ = 0;
};

/// A typed reader of T. Liveliness and deadline events are kept per writer (by the sender
/// field of the samples it delivered).
template <class T>
class DdsReader {
 public:
  DdsReader(DdsParticipant& p, const std::string& name, const DdsQos& qos);
  ~DdsReader();
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;
  /// Every valid sample that arrived since the last take, oldest first. Each one is validated
  /// before it is converted (comm/validation.hpp): against the scenario's shape once
  /// validateWith was called, else only against the message types' capacities; a sender id
  /// (Prediction, AgentStatus, the plant of MeasuredState) must come from the writer that holds
  /// it (SenderBinding). The rest is dropped, counted (rejected()) and logged once per reason.
  std::vector<T> take();
  /// Validate against `shape` from now on; `who` names this process in the log ("agent 2").
  void validateWith(const TeamShape& shape, const std::string& who);
  /// Samples dropped as invalid, per reason (RejectReason).
  const RejectCounts& rejected() const;
  /// Counts and logs a rejection the caller found (a Hello of another scenario).
  void reject(const Rejection& r, int sender);
  /// The same as bytes: the serialized samples as Cyclone holds them (a 4-byte encapsulation
  /// header, then the CDR payload), oldest first.
  std::vector<std::vector<std::uint8_t>> takeSerialized();
  /// Waits until data arrives or timeout_s passes; true if data is there.
  bool waitForData(double timeout_s);
  /// Writers currently matched (discovery).
  int matchedWriters() const;
  /// Senders (AgentStatus::sender, Prediction::sender) whose writer lost its liveliness and has
  /// not regained it (LIVELINESS_CHANGED, lease DdsQos::lease_s).
  std::set<int> notAliveSenders() const;
  /// Total LIVELINESS_CHANGED events that reported a writer not alive.
  long livelinessLost() const;
  /// Total REQUESTED_DEADLINE_MISSED events (DdsQos::deadline_s).
  long deadlinesMissed() const;

 private:
  struct Events;
  std::int32_t topic_ = 0, reader_ = 0, waitset_ = 0, readcond_ = 0;
  std::unique_ptr<Events> events_;
  std::optional<TeamShape> shape_;
  std::unique_ptr<RejectLog> log_;
  SenderBinding binding_;
};

/// Decodes one serialized sample of T (Prediction, MeasuredState, AgentStatus, Hello, Goal) from
/// bytes as the wire carries them (a 4-byte encapsulation header, CDR_LE or CDR_BE, then the
/// XCDR1 payload; what takeSerialized returns) with Cyclone's own stream normalizer (the bounds
/// checks a received sample passes), then validates it as DdsReader::take does (shape ==
/// nullptr: capacities only; no sender binding, there is no writer). nullopt and `out` set when
/// the sample is valid. For fuzzing: nothing in `bytes` is trusted.
template <class T>
std::optional<Rejection> decodeSample(std::span<const std::uint8_t> bytes, const TeamShape* shape,
                                      T& out);

}  // namespace cotrans
