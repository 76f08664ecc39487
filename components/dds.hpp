// Thin typed wrappers over Fast DDS: a participant, and a writer/reader per topic.
// Nodes use these; QoS comes from qos.hpp only.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <set>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/config.hpp"
#include "components/qos.hpp"

namespace iterum::dds {

// Topic names, one place.
inline constexpr const char* kMeasurementTopic = "iterum/measurement";
inline constexpr const char* kActuationTopic = "iterum/actuation";
inline constexpr const char* kTrialRecordTopic = "iterum/trial_record";
inline constexpr const char* kLearningUpdateTopic = "iterum/learning_update";
inline constexpr const char* kRunControlTopic = "iterum/run_control";
inline constexpr const char* kNodeStatusTopic = "iterum/node_status";
inline constexpr const char* kParameterEstimatesTopic = "iterum/parameter_estimates";
inline constexpr const char* kRunEventTopic = "iterum/run_event";
inline constexpr const char* kForeignWriterTopic = "iterum/foreign_writer";

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Seconds as a Fast DDS duration.
inline eprosima::fastrtps::Duration_t duration(double s) {
  const auto sec = static_cast<int32_t>(s);
  return {sec, static_cast<uint32_t>((s - sec) * 1e9)};
}

// A DDS participant, by its GUID prefix: which node a sample came from, or an endpoint
// belongs to.
using PeerId = std::array<std::uint8_t, 12>;
// As Fast DDS prints a GUID prefix: twelve hex bytes joined by dots ("01.0f.a3...").
std::string peer_text(const PeerId& p);

// The participants a writer's matched readers belong to, from Fast DDS' match callbacks
// (2.9 cannot list them: get_matched_subscriptions is unsupported). Owned by the
// Participant, which outlives its writers.
class WriterMatches : public eprosima::fastdds::dds::DataWriterListener {
 public:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  bool with(const PeerId& p) const {
    std::lock_guard<std::mutex> lock(m_);
    return std::any_of(readers_.begin(), readers_.end(),
                       [&](const Reader& r) { return std::equal(p.begin(), p.end(), r.begin()); });
  }

 private:
  using Reader = std::array<std::uint8_t, 16>;  // a reader's GUID: its participant's prefix, then its entity id
  mutable std::mutex m_;
  std::set<Reader> readers_;
};

template <class Msg>
class Writer {
 public:
  Writer() = default;
  explicit Writer(eprosima::fastdds::dds::DataWriter* w, const WriterMatches* matches = nullptr) : w_(w), matches_(matches) {}
  bool write(Msg& m) { return w_->write(&m); }
  // write(), retried while a full history (waiting for acknowledgements) blocks it, for at
  // most timeout_s: a slow reader delays the loop instead of failing it.
  bool write_within(Msg& m, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!w_->write(&m)) {
      if (std::chrono::steady_clock::now() > deadline) return false;
    }
    return true;
  }
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    w_->get_publication_matched_status(s);
    return s.current_count;
  }
  // Whether a reader of participant p is matched, i.e. what this writes now reaches p.
  // matched() alone cannot say: another participant's reader (a monitor, a probe) counts too.
  bool matched_with(const PeerId& p) const { return matches_ && matches_->with(p); }
  // Waits until every written sample is acknowledged by all matched readers.
  bool wait_acked(double timeout_s) {
    return w_->wait_for_acknowledgments(duration(timeout_s)) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

 private:
  eprosima::fastdds::dds::DataWriter* w_ = nullptr;
  const WriterMatches* matches_ = nullptr;
};

// A reader's listener, owned by the Participant (Fast DDS may still hold a pointer to it
// until the reader is deleted): the participants whose writers are matched (from the match
// callbacks, as WriterMatches: 2.9 cannot list them), and, once listened to, a
// data-available callback. stop() returns once no call is running and none will follow,
// so what the callback uses may then go.
class DataCallback : public eprosima::fastdds::dds::DataReaderListener {
 public:
  DataCallback() = default;
  void on_data_available(eprosima::fastdds::dds::DataReader*) override {
    std::lock_guard<std::mutex> lock(m_);
    if (f_) f_();
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void set(std::function<void()> f) {
    std::lock_guard<std::mutex> lock(m_);
    f_ = std::move(f);
  }
  void stop() {
    std::lock_guard<std::mutex> lock(m_);
    f_ = nullptr;
  }
  // The participant of each writer matched now (one entry per writer).
  std::vector<PeerId> writer_participants() const;

 private:
  using Writer = std::array<std::uint8_t, 16>;  // a writer's GUID: its participant's prefix, then its entity id
  std::mutex m_;
  std::function<void()> f_;
  mutable std::mutex writers_m_;
  std::set<Writer> writers_;
};

template <class Msg>
class Reader {
 public:
  Reader() = default;
  explicit Reader(eprosima::fastdds::dds::DataReader* r, const DataCallback* listener = nullptr) : r_(r), listener_(listener) {}
  // Takes the next valid sample, if any, without blocking; *received_ns (if given) is when
  // it reached this participant, on the system clock (CLOCK_REALTIME), in nanoseconds.
  // Its writer's participant goes to *sender if given (a reader two threads take from),
  // else to last_sender().
  bool take(Msg& m, std::int64_t* received_ns = nullptr, PeerId* sender = nullptr) {
    eprosima::fastdds::dds::SampleInfo info;
    while (r_->take_next_sample(&m, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        if (received_ns) *received_ns = info.reception_timestamp.to_ns();
        const auto& prefix = info.sample_identity.writer_guid().guidPrefix.value;
        std::copy(std::begin(prefix), std::end(prefix), sender ? sender->begin() : last_sender_.begin());
        return true;
      }
    }
    return false;
  }
  bool wait(double timeout_s) { return r_->wait_for_unread_message(duration(timeout_s)); }
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus s;
    r_->get_subscription_matched_status(s);
    return s.current_count;
  }
  eprosima::fastdds::dds::DataReader* native() const { return r_; }
  // The participant whose writer sent the sample take() returned last.
  const PeerId& last_sender() const { return last_sender_; }
  // The participant of each writer matched now (discovery: before any sample arrives).
  std::vector<PeerId> writer_participants() const { return listener_ ? listener_->writer_participants() : std::vector<PeerId>{}; }
  const DataCallback* listener() const { return listener_; }

 private:
  eprosima::fastdds::dds::DataReader* r_ = nullptr;
  const DataCallback* listener_ = nullptr;
  PeerId last_sender_{};
};

// Stops a DataCallback when it goes out of scope: declare it after what the callback uses.
class Listening {
 public:
  explicit Listening(DataCallback* c = nullptr) : c_(c) {}
  Listening(Listening&& o) noexcept : c_(o.c_) { o.c_ = nullptr; }
  Listening& operator=(Listening&& o) noexcept {
    if (this != &o) {
      if (c_) c_->stop();
      c_ = o.c_;
      o.c_ = nullptr;
    }
    return *this;
  }
  Listening(const Listening&) = delete;
  ~Listening() {
    if (c_) c_->stop();
  }

 private:
  DataCallback* c_;
};

class Participant {
 public:
  // role: plant, controller, supervisor, monitor (its DDS Security identity, if enabled).
  Participant(const config::DdsConfig& cfg, const std::string& role);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <class PubSubType>
  Writer<typename PubSubType::type> writer(const char* topic, TopicKind kind) {
    writer_matches_.push_back(std::make_unique<WriterMatches>());
    return Writer<typename PubSubType::type>(create_writer(topic, new PubSubType(), kind, writer_matches_.back().get()),
                                             writer_matches_.back().get());
  }
  template <class PubSubType>
  Reader<typename PubSubType::type> reader(const char* topic, TopicKind kind) {
    auto* l = new_listener();
    return Reader<typename PubSubType::type>(create_reader(topic, new PubSubType(), reader_qos(kind), l), l);
  }
  // A servo reader with a receive port, hence a receive thread, of its own (servo_reader_qos);
  // the thread is created now and inherits the calling thread's scheduling.
  template <class PubSubType>
  Reader<typename PubSubType::type> servo_reader(const char* topic, const std::string& address, int port) {
    auto* l = new_listener();
    return Reader<typename PubSubType::type>(create_reader(topic, new PubSubType(), servo_reader_qos(address, port), l), l);
  }
  // Calls on_data on Fast DDS' receive thread whenever samples arrive at `r` (samples that
  // arrived before are left for on_data's owner to take). The servo nodes answer there: a
  // thread hand-off less per step than waiting on the reader (BENCHMARKS.md section 6).
  template <class Msg>
  Listening listen(Reader<Msg>& r, std::function<void()> on_data) {
    return Listening(attach(r.native(), const_cast<DataCallback*>(r.listener()), std::move(on_data)));
  }
  // This participant's GUID prefix (what the others' last_sender() call it).
  PeerId id() const;

 private:
  eprosima::fastdds::dds::Topic* topic(const char* name, eprosima::fastdds::dds::TopicDataType* type);
  eprosima::fastdds::dds::DataWriter* create_writer(const char* topic, eprosima::fastdds::dds::TopicDataType* type,
                                                    TopicKind kind, WriterMatches* matches);
  eprosima::fastdds::dds::DataReader* create_reader(const char* topic, eprosima::fastdds::dds::TopicDataType* type,
                                                    const eprosima::fastdds::dds::DataReaderQos& qos, DataCallback* listener);
  DataCallback* new_listener() {
    callbacks_.push_back(std::make_unique<DataCallback>());
    return callbacks_.back().get();
  }

  DataCallback* attach(eprosima::fastdds::dds::DataReader* r, DataCallback* listener, std::function<void()> on_data);

  std::vector<std::unique_ptr<DataCallback>> callbacks_;  // outlive the readers (see ~Participant)
  std::vector<std::unique_ptr<WriterMatches>> writer_matches_;  // outlive the writers
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
};

// Polls `ready` every millisecond until it holds, the timeout passes, or stop is set.
template <class Pred>
bool wait_until(Pred ready, double timeout_s, const std::atomic<bool>& stop) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!ready()) {
    if (stop.load() || std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace iterum::dds
