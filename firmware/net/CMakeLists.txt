# The shared game state (issue: Shared game state over Cyclone DDS): the
# thesis' Muddleware database — an XML document addressed by XPath, with
# batches, scripts, watches and a crash-safe journal. The DDS transport is a
# later step; nothing here touches the network yet.
find_package(pugixml 1.11 REQUIRED)  # XPath 1.0 and the DOM (libpugixml-dev)

marq_add_room(net
  SOURCES operation.cpp state_document.cpp batch.cpp wire.cpp script.cpp watch.cpp
          file_io.cpp journal.cpp snapshot.cpp state_store.cpp
  PUBLIC_DEPS marq::base pugixml::pugixml)
