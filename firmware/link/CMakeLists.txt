# The room for links (docs/gateway.md): the link protocol a handheld and a
# Bluetooth relay gateway speak (frames, sequence numbers, cumulative acks,
# fragmentation, back-pressure, the resumable handshake), and the one link
# transport interface with its implementations: AF_UNIX SOCK_SEQPACKET (host
# tests), LE L2CAP CoC and RFCOMM (BlueZ headers, one option each). Below
# net: it carries bytes, and knows nothing of the state.
set(marq_link_sources frame.cpp handshake.cpp link_endpoint.cpp seqpacket_link.cpp
    unix_seqpacket.cpp stream_link.cpp link_address.cpp handheld_link.cpp gateway_sessions.cpp)
set(marq_link_deps "")
if(MARQ_WITH_L2CAP)
  list(APPEND marq_link_sources bluetooth/l2cap.cpp)
  list(APPEND marq_link_deps PkgConfig::MARQ_BLUEZ)
else()
  list(APPEND marq_link_sources bluetooth/l2cap_unavailable.cpp)
endif()
if(MARQ_WITH_RFCOMM)
  list(APPEND marq_link_sources bluetooth/rfcomm.cpp)
  list(APPEND marq_link_deps PkgConfig::MARQ_BLUEZ)
else()
  list(APPEND marq_link_sources bluetooth/rfcomm_unavailable.cpp)
endif()
list(REMOVE_DUPLICATES marq_link_deps)

marq_add_room(link
  SOURCES ${marq_link_sources}
  PUBLIC_DEPS marq::base
  PRIVATE_DEPS ${marq_link_deps})
