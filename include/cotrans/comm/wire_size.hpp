// The size of a team message on the wire, from the CDR rules (docs/transport.md, "Messages and
// the wire format"): what the in-process runs count as the bytes a DDS team would send
// (TransportStats::prediction_bytes; docs/scaling.md).
#pragma once

#include <cstddef>

#include "cotrans/agent/messages.hpp"

namespace cotrans {

/// The serialized size in bytes of the prediction as its IDL type (idl/cotrans.idl,
/// `Prediction_`) in plain CDR (XCDR1, little endian): the 4-byte encapsulation header and the
/// payload, each primitive aligned to its size from the payload's start, a sequence as a uint32
/// length and its elements. RTPS and UDP headers are not in it. Dds.WireSizeIsTheSerializedSize
/// checks it against the bytes Cyclone DDS serializes.
std::size_t wireSize(const Prediction& p);

}  // namespace cotrans
