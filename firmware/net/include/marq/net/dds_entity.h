#pragma once
/// \file
/// A small RAII layer over the Cyclone DDS C API (dds/dds.h; Debian ships no
/// C++ binding). Every entity is owned by exactly one object and deleted with
/// it; DDS deletes an entity's children with it, so a Participant outlives
/// everything created from it. Every failing call throws marq::Error naming
/// the call and dds_strretcode().
///
/// Only available when built with MARQ_WITH_DDS.
///
/// Thread safety: DDS entities are thread-safe; these wrappers add no state
/// of their own except Domain's process-wide registry (locked).

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace marq::net::dds {

/// Throws marq::Error("WHAT: <dds_strretcode>") when `rc` is negative;
/// returns it otherwise.
dds_return_t check(dds_return_t rc, std::string_view what);

/// Owns one dds_entity_t.
class Entity {
public:
    Entity() = default;
    explicit Entity(dds_entity_t handle) : handle_(handle) {}
    ~Entity() { reset(); }
    Entity(const Entity&) = delete;
    Entity& operator=(const Entity&) = delete;
    Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
    Entity& operator=(Entity&& other) noexcept {
        if (this != &other) {
            reset();
            handle_ = std::exchange(other.handle_, 0);
        }
        return *this;
    }
    dds_entity_t get() const { return handle_; }
    explicit operator bool() const { return handle_ > 0; }
    void reset();

private:
    dds_entity_t handle_ = 0;
};

/// QoS builder: `Qos().reliable().transientLocal().keepLast(1)`.
class Qos {
public:
    Qos();
    ~Qos();
    Qos(const Qos& other);
    Qos& operator=(const Qos&) = delete;

    Qos& reliable(std::chrono::milliseconds maxBlocking = std::chrono::milliseconds(100));
    Qos& bestEffort();
    Qos& volatileDurability();
    Qos& transientLocal();
    Qos& keepLast(std::int32_t depth);
    Qos& keepAll();
    /// What a transient-local writer keeps per instance for readers that
    /// match later (DDS durability service history; default 1).
    Qos& durabilityHistory(std::int32_t depth);
    Qos& partitions(const std::vector<std::string>& names);
    /// Keep instances when their writer goes away (late joiners still see them).
    Qos& noAutodispose();
    /// Participant liveliness: how long peers keep us after we fall silent.
    Qos& lease(std::chrono::milliseconds duration);
    const dds_qos_t* get() const { return qos_; }

private:
    dds_qos_t* qos_;
};

/// A DDS domain created from a Cyclone configuration (XML), shared by every
/// participant of the process on that domain id: Cyclone allows one
/// configuration per domain and process.
class Domain {
public:
    /// The process' domain `id`, created with `configXml` on first use.
    /// Throws if the domain exists already with a different configuration.
    static std::shared_ptr<Domain> acquire(dds_domainid_t id, const std::string& configXml);
    ~Domain();
    Domain(const Domain&) = delete;
    Domain& operator=(const Domain&) = delete;
    dds_domainid_t id() const { return id_; }

private:
    Domain(dds_domainid_t id, std::string configXml, dds_entity_t handle);
    dds_domainid_t id_;
    std::string configXml_;
    Entity handle_;
};

class Participant {
public:
    Participant(std::shared_ptr<Domain> domain, const Qos& qos);
    dds_entity_t get() const { return handle_.get(); }

private:
    std::shared_ptr<Domain> domain_;  // outlives the participant
    Entity handle_;
};

Entity createTopic(const Participant& participant, const dds_topic_descriptor_t& descriptor,
                   const std::string& name, const Qos& qos);
Entity createPublisher(const Participant& participant, const Qos& qos);
Entity createSubscriber(const Participant& participant, const Qos& qos);

/// A typed data writer for an idlc-generated type T.
template <typename T>
class Writer {
public:
    Writer() = default;
    Writer(dds_entity_t publisherOrParticipant, const Entity& topic, const Qos& qos)
        : handle_(check(dds_create_writer(publisherOrParticipant, topic.get(), qos.get(), nullptr),
                        "dds_create_writer")) {}
    void write(const T& sample) const { check(dds_write(handle_.get(), &sample), "dds_write"); }
    /// Readers currently matched (0: nobody would receive what we write).
    std::uint32_t matchedReaders() const {
        dds_publication_matched_status_t status{};
        check(dds_get_publication_matched_status(handle_.get(), &status),
              "dds_get_publication_matched_status");
        return status.current_count;
    }
    /// Counts every match ever made: a change means a reader (re)appeared.
    std::uint32_t totalMatches() const {
        dds_publication_matched_status_t status{};
        check(dds_get_publication_matched_status(handle_.get(), &status),
              "dds_get_publication_matched_status");
        return status.total_count;
    }
    dds_entity_t get() const { return handle_.get(); }
    explicit operator bool() const { return static_cast<bool>(handle_); }

private:
    Entity handle_;
};

/// A typed data reader; take() lends the samples (no copy) to a callback.
template <typename T>
class Reader {
public:
    Reader() = default;
    Reader(dds_entity_t subscriberOrParticipant, const Entity& topic, const Qos& qos)
        : handle_(check(dds_create_reader(subscriberOrParticipant, topic.get(), qos.get(), nullptr),
                        "dds_create_reader")) {}
    /// Takes up to `max` samples; `visit(const T&, const dds_sample_info_t&)`
    /// sees each valid one. Returns how many were taken (valid or not).
    template <typename Visit>
    int take(Visit&& visit, int max = 64) const {
        constexpr int kBatch = 64;
        void* samples[kBatch] = {};
        dds_sample_info_t infos[kBatch];
        const int want = max < kBatch ? max : kBatch;
        const dds_return_t n =
            check(dds_take(handle_.get(), samples, infos, static_cast<size_t>(want),
                           static_cast<uint32_t>(want)),
                  "dds_take");
        struct Loan {
            dds_entity_t reader;
            void** samples;
            dds_return_t n;
            ~Loan() {
                if (n > 0) dds_return_loan(reader, samples, n);
            }
        } loan{handle_.get(), samples, n};
        for (dds_return_t i = 0; i < n; ++i)
            if (infos[i].valid_data) visit(*static_cast<const T*>(samples[i]), infos[i]);
        return static_cast<int>(n);
    }
    std::uint32_t matchedWriters() const {
        dds_subscription_matched_status_t status{};
        check(dds_get_subscription_matched_status(handle_.get(), &status),
              "dds_get_subscription_matched_status");
        return status.current_count;
    }
    dds_entity_t get() const { return handle_.get(); }
    explicit operator bool() const { return static_cast<bool>(handle_); }

private:
    Entity handle_;
};

/// Wakes a WaitSet from another thread or a signal-safe context.
class GuardCondition {
public:
    explicit GuardCondition(const Participant& participant);
    void trigger() const;
    void clear() const;
    dds_entity_t get() const { return handle_.get(); }

private:
    Entity handle_;
};

/// Blocks until one of its attached conditions triggers.
class WaitSet {
public:
    explicit WaitSet(const Participant& participant);
    /// `entity` is a reader (woken when data arrives: a read condition is
    /// created for it) or a condition; `token` is returned when it triggers.
    void attachReader(dds_entity_t reader, dds_attach_t token);
    void attachCondition(dds_entity_t condition, dds_attach_t token);
    /// Tokens of what triggered; empty on timeout.
    std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout);

private:
    Entity handle_;
    std::vector<Entity> readConditions_;
};

}  // namespace marq::net::dds
