#pragma once
// A thin RAII layer over Cyclone DDS's C API: participant, topic, typed writer and reader, a
// waitset reception thread, and reader listener events (deadline missed, liveliness changed,
// writers matched) delivered to the application through a queue it polls, and filters that judge
// each sample on arrival, before it can displace the newest one in a reader's history.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <dds/dds.h>

#include "common/clock.hpp"
#include "common/spsc_queue.hpp"
#include "protocol/security.hpp"
#include "protocol/streams.hpp"

namespace tether {

/// A failed DDS call: what was attempted and Cyclone's reason.
class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t code);
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

/// Returns e when it is a valid entity, throws DdsError naming `what` otherwise.
dds_entity_t checkEntity(dds_entity_t e, const std::string& what);

/// Owns one DDS entity; deleting it deletes its children.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  void reset();

 private:
  dds_entity_t handle_ = 0;
};

/// A DDS participant in one domain. The first one in a process applies useTetherDdsConfig().
/// With enabled SecurityOptions the files are checked first (checkSecurityFiles: SecurityError, one
/// line naming the file) and passed to Cyclone as dds.sec.* QoS properties: the participant then
/// only matches peers authenticated by the same identity CA and allowed by their permissions.
class Participant {
 public:
  explicit Participant(dds_domainid_t domain);
  Participant(dds_domainid_t domain, const SecurityOptions& security);
  dds_entity_t handle() const { return entity_.get(); }
  dds_domainid_t domain() const { return domain_; }
  bool secure() const { return secure_; }

 private:
  Entity entity_;
  dds_domainid_t domain_;
  bool secure_ = false;
};

/// A DDS GUID (participant or endpoint); the participant part identifies the peer process's
/// participant, which DDS Security authenticates (its GUID prefix is bound to its certificate).
struct Guid {
  std::uint8_t v[16] = {};
  bool operator==(const Guid& other) const;
  bool operator!=(const Guid& other) const { return !(*this == other); }
  bool isNil() const;
  /// "0123abcd:..." for logs.
  std::string str() const;
};
/// The GUID of a Cyclone GUID (endpoint keys in built-in topics).
Guid guidOf(const dds_guid_t& g);
/// A participant's own GUID. Throws DdsError when Cyclone cannot say.
Guid participantGuid(const Participant& participant);

/// Who wrote a sample a reader received: the writer's GUID and its participant's GUID, from the
/// publication handle in dds_sample_info_t. False when the writer is no longer matched.
struct WriterIdentity {
  Guid writer;
  Guid participant;
};
bool matchedWriterIdentity(dds_entity_t reader, dds_instance_handle_t publication,
                           WriterIdentity& out);

/// Owned dds_qos_t built from a StreamQos.
using QosPtr = std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)>;
QosPtr makeQos(const StreamQos& qos);

/// A topic of IDL type T; by default "tether/<robot>/<stream>" with the stream's default QoS.
template <typename T>
class Topic {
 public:
  Topic(const Participant& participant, std::string_view robot)
      : Topic(participant, topicName(robot, StreamTraits<T>::kStream),
              defaultQos(StreamTraits<T>::kStream)) {}
  Topic(const Participant& participant, std::string name, const StreamQos& qos)
      : name_(std::move(name)), qos_(qos) {
    const QosPtr q = makeQos(qos_);
    entity_ =
        Entity(checkEntity(dds_create_topic(participant.handle(), StreamTraits<T>::descriptor(),
                                            name_.c_str(), q.get(), nullptr),
                           "create topic " + name_));
  }

  dds_entity_t handle() const { return entity_.get(); }
  const std::string& name() const { return name_; }
  const StreamQos& qos() const { return qos_; }

  /// Cyclone calls filter(sample, info, arg) for each sample arriving at the readers created on
  /// this topic entity afterwards, before the sample enters their history; false drops it. Set it
  /// before creating a reader (Cyclone's rule; Reader does so with a SampleFilter).
  void setFilter(dds_topic_filter_sample_sampleinfo_arg_fn filter, void* arg) {
    dds_topic_filter f{};
    f.mode = DDS_TOPIC_FILTER_SAMPLE_SAMPLEINFO_ARG;
    f.f.sample_sampleinfo_arg = filter;
    f.arg = arg;
    const dds_return_t rc = dds_set_topic_filter_extended(entity_.get(), &f);
    if (rc != DDS_RETCODE_OK) throw DdsError("set filter on topic " + name_, rc);
  }

 private:
  std::string name_;
  StreamQos qos_;
  Entity entity_;
};

/// Judges each sample as it arrives, on Cyclone's receive threads, before it enters a reader's
/// history: a sample it refuses never displaces the newest admitted one in a keep-last slot.
/// Cyclone may call admit() from several threads at once, with the reader's history locked: it
/// must be short, thread-safe, allocation-free and call no DDS operation (count with atomics, log
/// later from the reading thread). writerLost() is told (on a listener thread) when a matched
/// writer stops being alive or unmatches. It must outlive the Reader it is given to.
template <typename T>
class SampleFilter {
 public:
  virtual bool admit(const T& sample, const dds_sample_info_t& info) = 0;
  virtual void writerLost(dds_instance_handle_t) {}

 protected:
  ~SampleFilter() = default;
};

/// Binds a reader to one writer: the first whose sample the filter asks about (after its own
/// checks), kept while that writer is alive; after it is lost (liveliness or unmatched) the next
/// writer to send binds. A writer's instance handle identifies it and, through it, its participant
/// (a restarted process is a new participant with new writers). The filter side (admit,
/// writerLost) is lock-free and allocation-free; report() names writers in the log and runs on the
/// reading thread.
class WriterBinding {
 public:
  /// True when publication is the bound writer, or none is bound and it now is.
  bool admit(dds_instance_handle_t publication);
  /// Unbinds when publication is the bound writer.
  void writerLost(dds_instance_handle_t publication);

  /// The bound writer's handle; 0 when none is bound.
  dds_instance_handle_t bound() const { return bound_.load(std::memory_order_acquire); }
  /// Samples refused because another writer is bound.
  std::uint64_t refused() const { return refused_.load(std::memory_order_relaxed); }
  /// How many times a writer was bound (1 + rebinds).
  std::uint64_t binds() const { return binds_.load(std::memory_order_relaxed); }
  /// Losses of the bound writer.
  std::uint64_t losses() const { return losses_.load(std::memory_order_relaxed); }

  /// Off the receive thread (the reader's own thread): names a newly bound writer's participant
  /// (info) and, once each, the participants whose samples were refused (warning), as
  /// "<stream>: ...". Allocates only when it names a writer for the first time.
  void report(dds_entity_t reader, const std::string& stream);
  /// The bound writer's participant as report() last resolved it (nil before).
  const Guid& boundParticipant() const { return bound_participant_; }
  /// The participants report() named as refused, in order (at most kNamed).
  std::size_t refusedParticipantCount() const { return named_count_; }
  const Guid& refusedParticipant(std::size_t i) const { return named_[i]; }
  static constexpr std::size_t kNamed = 16;

 private:
  std::atomic<dds_instance_handle_t> bound_{0};
  std::atomic<dds_instance_handle_t> last_refused_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> binds_{0};
  std::atomic<std::uint64_t> losses_{0};
  // report()'s own (the reading thread's)
  dds_instance_handle_t reported_bound_ = 0;
  dds_instance_handle_t reported_refused_ = 0;
  Guid bound_participant_;
  std::array<Guid, kNamed> named_{};
  std::size_t named_count_ = 0;
  std::array<dds_instance_handle_t, 4 * kNamed> resolved_{};  // refused writers looked up
  std::size_t resolved_count_ = 0;
  bool named_full_logged_ = false;
};

/// What a reader's listener reports. Trivially copyable, so queueing it allocates nothing.
struct StreamEvent {
  enum class Kind : std::uint8_t {
    kDeadlineMissed,     // no sample within the deadline; total_count counts misses so far
    kLivelinessChanged,  // a writer became alive or not alive (lost its lease, or was deleted)
    kMatched,            // a writer matched or unmatched; alive_count is the current match count
  };
  Kind kind = Kind::kDeadlineMissed;
  char topic[48] = {};  // topic name, truncated
  TimeNs time = 0;      // CLOCK_MONOTONIC when Cyclone reported it
  std::uint32_t total_count = 0;
  std::int32_t alive_count = 0;      // liveliness: writers alive now; matched: current matches
  std::int32_t not_alive_count = 0;  // liveliness: writers known but not alive
  std::int32_t alive_change = 0;
  std::int32_t not_alive_change = 0;
  // liveliness: the writer whose liveliness changed; matched: the last writer matched or unmatched
  dds_instance_handle_t publication_handle = 0;

  /// A writer stopped being alive (lease expired or deleted).
  bool writerLost() const { return kind == Kind::kLivelinessChanged && alive_change < 0; }
};

const char* eventKindName(StreamEvent::Kind kind);

/// Listener events from any number of readers (Cyclone's threads) to one consumer thread. Pushing
/// takes a short lock and never allocates; a full queue drops the event and counts it.
class EventQueue {
 public:
  explicit EventQueue(std::size_t capacity = 256) : queue_(capacity) {}
  void push(const StreamEvent& event);
  /// The oldest event into `out`; false when there is none.
  bool poll(StreamEvent& out) { return queue_.tryPop(out); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::mutex push_mutex_;
  SpscQueue<StreamEvent> queue_;
  std::atomic<std::uint64_t> dropped_{0};
};

namespace detail {
/// Installs the listener callbacks that turn reader statuses into StreamEvents.
struct ReaderListenerContext {
  EventQueue* events = nullptr;
  std::string topic;
  std::function<void()> on_data;  // set: drain the reader on data available
  std::function<void(dds_instance_handle_t)> writer_lost;  // set: told of each lost writer
};
dds_listener_t* makeReaderListener(ReaderListenerContext* context);
void setReaderListener(dds_entity_t reader, ReaderListenerContext* context);
std::uint32_t publicationMatches(dds_entity_t writer);
std::uint32_t subscriptionMatches(dds_entity_t reader);
}  // namespace detail

template <typename T>
class Writer {
 public:
  Writer(const Participant& participant, const Topic<T>& topic) {
    const QosPtr q = makeQos(topic.qos());
    entity_ = Entity(
        checkEntity(dds_create_writer(participant.handle(), topic.handle(), q.get(), nullptr),
                    "create writer on " + topic.name()));
  }

  /// Publishes one sample; false (and counted) when Cyclone refuses it.
  bool write(const T& sample) {
    if (dds_write(entity_.get(), &sample) == DDS_RETCODE_OK) return true;
    ++write_errors_;
    return false;
  }
  std::uint32_t matchedReaders() const { return detail::publicationMatches(entity_.get()); }
  std::uint64_t writeErrors() const { return write_errors_; }
  dds_entity_t handle() const { return entity_.get(); }

 private:
  Entity entity_;
  std::uint64_t write_errors_ = 0;
};

template <typename T>
class Reader {
 public:
  Reader(const Reader&) = delete;  // handlers hold its address
  Reader& operator=(const Reader&) = delete;

  /// With `events`, deadline-missed, liveliness-changed and matched statuses are pushed there.
  Reader(const Participant& participant, const Topic<T>& topic, EventQueue* events = nullptr)
      : context_(std::make_unique<detail::ReaderListenerContext>()) {
    context_->events = events;
    context_->topic = topic.name();
    const QosPtr q = makeQos(topic.qos());
    dds_listener_t* listener =
        events != nullptr ? detail::makeReaderListener(context_.get()) : nullptr;
    const dds_entity_t reader =
        dds_create_reader(participant.handle(), topic.handle(), q.get(), listener);
    if (listener != nullptr) dds_delete_listener(listener);
    entity_ = Entity(checkEntity(reader, "create reader on " + topic.name()));
  }

  /// With a filter that judges each sample on arrival (see SampleFilter): the reader reads a topic
  /// entity of its own carrying the filter (Cyclone filters per topic entity). The filter outlives
  /// the reader.
  Reader(const Participant& participant, const Topic<T>& topic, SampleFilter<T>& filter,
         EventQueue* events = nullptr)
      : context_(std::make_unique<detail::ReaderListenerContext>()),
        filtered_topic_(std::make_unique<Topic<T>>(participant, topic.name(), topic.qos())) {
    context_->events = events;
    context_->topic = topic.name();
    context_->writer_lost = [&filter](dds_instance_handle_t h) {
      filter.writerLost(h);
    };
    filtered_topic_->setFilter(
        [](const void* sample, const dds_sample_info_t* info, void* arg) {
          return static_cast<SampleFilter<T>*>(arg)->admit(*static_cast<const T*>(sample), *info);
        },
        &filter);
    const QosPtr q = makeQos(topic.qos());
    dds_listener_t* listener = detail::makeReaderListener(context_.get());
    const dds_entity_t reader =
        dds_create_reader(participant.handle(), filtered_topic_->handle(), q.get(), listener);
    dds_delete_listener(listener);
    entity_ = Entity(checkEntity(reader, "create filtered reader on " + topic.name()));
  }

  /// Takes every pending sample and keeps the newest valid one in `out` (which is left untouched
  /// when there is none). Deserialises into `out` directly: no allocation for Tether's types.
  bool takeLatest(T& out) {
    bool any = false;
    takeEach([&](const T& sample, const dds_sample_info_t&) {
      out = sample;
      any = true;
    });
    return any;
  }

  /// Calls f(sample, info) for each pending valid sample, oldest first; returns how many.
  template <typename F>
  std::size_t takeEach(F&& f) {
    std::size_t n = 0;
    for (;;) {
      void* buffers[1] = {&scratch_};
      dds_sample_info_t info[1];
      const dds_return_t got = dds_take(entity_.get(), buffers, info, 1, 1);
      if (got <= 0) break;
      if (!info[0].valid_data) continue;
      ++n;
      f(static_cast<const T&>(scratch_), static_cast<const dds_sample_info_t&>(info[0]));
    }
    return n;
  }

  /// Inline reception: on_sample(const T&, const dds_sample_info_t&) runs on Cyclone's receive
  /// thread as each sample arrives, with no thread hop (the lowest latency). It must be short and
  /// never block: validate, then publish into a TripleBuffer or an SpscQueue. Use either this or a
  /// ReceiveThread for one reader, not both.
  template <typename F>
  void onData(F on_sample) {
    context_->on_data = [this, on_sample = std::move(on_sample)]() mutable {
      takeEach(on_sample);
    };
    detail::setReaderListener(entity_.get(), context_.get());
  }

  std::uint32_t matchedWriters() const { return detail::subscriptionMatches(entity_.get()); }
  dds_entity_t handle() const { return entity_.get(); }
  const std::string& topicName() const { return context_->topic; }

 private:
  std::unique_ptr<detail::ReaderListenerContext> context_;  // outlives the reader entity
  std::unique_ptr<Topic<T>> filtered_topic_;                // with a filter: the reader's own
  T scratch_{};
  Entity entity_;  // deleted first: no callback runs once it is gone
};

/// One thread that waits on a waitset and drains readers as samples arrive, calling the handler
/// registered for each. Register every reader before start(); stop() (or the destructor) joins.
/// Destroy it before the readers it drains.
class ReceiveThread {
 public:
  explicit ReceiveThread(const Participant& participant);
  ~ReceiveThread();
  ReceiveThread(const ReceiveThread&) = delete;
  ReceiveThread& operator=(const ReceiveThread&) = delete;

  /// on_sample(const T&, const dds_sample_info_t&) runs on the reception thread for each sample.
  template <typename T, typename F>
  void add(Reader<T>& reader, F on_sample) {
    addDrain(reader.handle(),
             [&reader, on_sample = std::move(on_sample)]() mutable { reader.takeEach(on_sample); });
  }

  void start();
  void stop();

 private:
  void addDrain(dds_entity_t reader, std::function<void()> drain);
  void run();

  struct Handler {
    Entity condition;
    std::function<void()> drain;
  };
  Entity waitset_;
  Entity guard_;
  std::vector<Handler> handlers_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace tether
