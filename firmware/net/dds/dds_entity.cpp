#include "marq/net/dds_entity.h"

#include <algorithm>
#include <map>
#include <mutex>

#include "marq/base/error.h"

namespace marq::net::dds {

dds_return_t check(dds_return_t rc, std::string_view what) {
    if (rc < 0) throw Error(std::string(what) + ": " + dds_strretcode(rc));
    return rc;
}

void Entity::reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
}

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::~Qos() { dds_delete_qos(qos_); }
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) { dds_copy_qos(qos_, other.qos_); }

Qos& Qos::reliable(std::chrono::milliseconds maxBlocking) {
    dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(maxBlocking.count()));
    return *this;
}
Qos& Qos::bestEffort() {
    dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
    return *this;
}
Qos& Qos::volatileDurability() {
    dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
    return *this;
}
Qos& Qos::transientLocal() {
    dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
    return *this;
}
Qos& Qos::keepLast(std::int32_t depth) {
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
    return *this;
}
Qos& Qos::keepAll() {
    dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    return *this;
}
Qos& Qos::durabilityHistory(std::int32_t depth) {
    dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    return *this;
}
Qos& Qos::partitions(const std::vector<std::string>& names) {
    std::vector<const char*> raw;
    raw.reserve(names.size());
    for (const auto& n : names) raw.push_back(n.c_str());
    dds_qset_partition(qos_, static_cast<uint32_t>(raw.size()), raw.data());
    return *this;
}
Qos& Qos::noAutodispose() {
    dds_qset_writer_data_lifecycle(qos_, false);
    return *this;
}
Qos& Qos::lease(std::chrono::milliseconds duration) {
    dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(duration.count()));
    return *this;
}

namespace {
std::mutex domainsMutex;
std::map<dds_domainid_t, std::weak_ptr<Domain>> domains;
}  // namespace

Domain::Domain(dds_domainid_t id, std::string configXml, dds_entity_t handle)
    : id_(id), configXml_(std::move(configXml)), handle_(handle) {}

Domain::~Domain() = default;

std::shared_ptr<Domain> Domain::acquire(dds_domainid_t id, const std::string& configXml) {
    const std::lock_guard lock(domainsMutex);
    if (auto existing = domains[id].lock()) {
        if (existing->configXml_ != configXml) {
            throw Error("DDS domain " + std::to_string(id) +
                        " is already open in this process with another configuration");
        }
        return existing;
    }
    const dds_entity_t handle = dds_create_domain(id, configXml.c_str());
    check(handle, "dds_create_domain " + std::to_string(id));
    std::shared_ptr<Domain> domain(new Domain(id, configXml, handle));
    domains[id] = domain;
    return domain;
}

Participant::Participant(std::shared_ptr<Domain> domain, const Qos& qos)
    : domain_(std::move(domain)),
      handle_(check(dds_create_participant(domain_->id(), qos.get(), nullptr),
                    "dds_create_participant")) {}

Entity createTopic(const Participant& participant, const dds_topic_descriptor_t& descriptor,
                   const std::string& name, const Qos& qos) {
    return Entity(
        check(dds_create_topic(participant.get(), &descriptor, name.c_str(), qos.get(), nullptr),
              "dds_create_topic " + name));
}

Entity createPublisher(const Participant& participant, const Qos& qos) {
    return Entity(
        check(dds_create_publisher(participant.get(), qos.get(), nullptr), "dds_create_publisher"));
}

Entity createSubscriber(const Participant& participant, const Qos& qos) {
    return Entity(check(dds_create_subscriber(participant.get(), qos.get(), nullptr),
                        "dds_create_subscriber"));
}

GuardCondition::GuardCondition(const Participant& participant)
    : handle_(check(dds_create_guardcondition(participant.get()), "dds_create_guardcondition")) {}

void GuardCondition::trigger() const {
    check(dds_set_guardcondition(handle_.get(), true), "dds_set_guardcondition");
}

void GuardCondition::clear() const {
    check(dds_set_guardcondition(handle_.get(), false), "dds_set_guardcondition");
}

WaitSet::WaitSet(const Participant& participant)
    : handle_(check(dds_create_waitset(participant.get()), "dds_create_waitset")) {}

void WaitSet::attachReader(dds_entity_t reader, dds_attach_t token) {
    Entity condition(
        check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition"));
    attachCondition(condition.get(), token);
    readConditions_.push_back(std::move(condition));
}

void WaitSet::attachCondition(dds_entity_t condition, dds_attach_t token) {
    check(dds_waitset_attach(handle_.get(), condition, token), "dds_waitset_attach");
}

std::vector<dds_attach_t> WaitSet::wait(std::chrono::nanoseconds timeout) {
    dds_attach_t triggered[16];
    const dds_return_t n =
        check(dds_waitset_wait(handle_.get(), triggered, 16, timeout.count()), "dds_waitset_wait");
    return {triggered, triggered + std::min<dds_return_t>(n, 16)};
}

}  // namespace marq::net::dds
