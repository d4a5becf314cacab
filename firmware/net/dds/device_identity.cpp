#include "device_identity.h"

#include <unistd.h>

#include "marq/base/error.h"
#include "marq/net/security_provisioning.h"
#include "state_protocol.h"

namespace marq::net {

std::string protocol::deviceOfPartition(std::string_view partition) {
    if (partition.substr(0, kDevicePrefix.size()) != kDevicePrefix) return {};
    const std::string_view device = partition.substr(kDevicePrefix.size());
    return validDeviceName(device) ? std::string(device) : std::string();
}

std::string localDevice(const TransportConfig& config, std::string_view claimed) {
    if (config.security.enabled) {
        std::string subject = certificateDevice(config.security.certificate);
        if (!claimed.empty() && claimed != subject)
            throw Error("device '" + std::string(claimed) + "' is not the subject of " +
                        config.security.certificate.string() + " (CN=" + subject +
                        "): a device writes only under its own certificate's name");
        return subject;
    }
    std::string name(claimed);
    if (name.empty()) {
        char host[65] = "device";
        ::gethostname(host, sizeof host - 1);
        name = host;
    }
    name = name.substr(0, 64);
    for (char& c : name)
        if (!validDeviceName(std::string_view(&c, 1))) c = '_';
    return name;
}

const std::string& WriterDevices::deviceOf(dds_instance_handle_t publication) {
    const auto known = cache_.find(publication);
    if (known != cache_.end()) return known->second;
    std::string device = lookUp(publication);
    // A writer not matched (any more) is not cached: it may match later.
    static const std::string kUnknown;
    if (device.empty()) return kUnknown;
    if (cache_.size() >= kMaxWriters) cache_.clear();
    return cache_.emplace(publication, std::move(device)).first->second;
}

std::string WriterDevices::lookUp(dds_instance_handle_t publication) const {
    dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader_, publication);
    if (endpoint == nullptr) return {};
    uint32_t count = 0;
    char** names = nullptr;
    std::string device;
    if (endpoint->qos != nullptr && dds_qget_partition(endpoint->qos, &count, &names) && count == 1)
        device = protocol::deviceOfPartition(names[0]);
    for (uint32_t i = 0; i < count; ++i) dds_free(names[i]);
    dds_free(names);
    dds_builtintopic_free_endpoint(endpoint);
    return device;
}

}  // namespace marq::net
