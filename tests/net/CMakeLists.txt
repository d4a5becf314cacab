# Tests of firmware/net (the shared game state).
marq_add_test(test_net
  SOURCES test_state_document.cpp test_wire.cpp test_batch.cpp test_script.cpp test_watch.cpp
          test_persistence.cpp test_crash.cpp
  LIBS marq::net)
