# Tests of firmware/net (the shared game state).
marq_add_test(test_net
  SOURCES test_state_document.cpp test_wire.cpp test_batch.cpp test_script.cpp test_watch.cpp
          test_persistence.cpp test_crash.cpp test_request_session.cpp
  LIBS marq::net)

if(MARQ_WITH_DDS)
  # Real DDS traffic between processes on loopback: marq-stated and clients.
  marq_add_test(test_net_dds
    SOURCES test_dds_state.cpp test_dds_netns.cpp
    LIBS marq::net marq_net_idl)
  target_include_directories(test_net_dds PRIVATE ${MARQ_NET_DDS_PRIVATE_INCLUDES})
  target_compile_definitions(test_net_dds PRIVATE MARQ_STATED_BINARY="$<TARGET_FILE:marq-stated>")
  add_dependencies(test_net_dds marq-stated marq)
endif()
