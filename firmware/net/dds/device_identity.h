#pragma once
// Private: which device wrote a sample, and which device this process is
// (docs/state.md, "Per-device rights").
//
// A device writes only in its own partition "marq.d.DEVICE", and with DDS
// Security on, its signed permissions let it write nowhere else: Cyclone's
// access control refuses the writer locally and, on the reading side, a
// remote writer whose partitions its owner's grant does not cover
// (check_remote_datawriter). So the partition of the writer a sample came
// from names the device that wrote it, and a reader compares that with
// what the sample claims.

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_map>

#include "marq/net/dds_entity.h"
#include "marq/net/state_transport.h"

namespace marq::net {

/// This process' device name for the partitions it writes in. With
/// security on: the subject of its certificate (certificateDevice), so the
/// grant matches; `claimed`, when not empty, must be that name (a device
/// publishes telemetry only under its own). With security off: `claimed`,
/// else the host name, with characters a partition cannot hold replaced by
/// '_'. Throws marq::Error naming the certificate or the mismatch.
std::string localDevice(const TransportConfig& config, std::string_view claimed = {});

/// The device that wrote a sample, found from the sample's publication
/// handle: the matched writer's partition QoS (dds_get_matched_publication_data).
/// One look-up per writer, then cached: the cache is cleared when it holds
/// kMaxWriters, so it stays bounded however many devices come and go.
class WriterDevices {
public:
    explicit WriterDevices(dds_entity_t reader) : reader_(reader) {}

    /// The writer's device, or empty when the writer is not matched (any
    /// more), has not exactly one partition, or that is not a device's.
    const std::string& deviceOf(dds_instance_handle_t publication);

    static constexpr std::size_t kMaxWriters = 4096;

private:
    std::string lookUp(dds_instance_handle_t publication) const;

    dds_entity_t reader_;
    std::unordered_map<dds_instance_handle_t, std::string> cache_;
};

}  // namespace marq::net
