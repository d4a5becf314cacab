# Tests of firmware/link: the frame and handshake codecs, the endpoint's
# fragmentation, acks, back-pressure and resumption over AF_UNIX (seeded
# random link drops), the RFCOMM framing over a stream socket, and the
# Bluetooth backends' errors without a radio.
marq_add_test(test_link
  SOURCES test_frame.cpp test_endpoint.cpp test_transports.cpp test_roaming.cpp
  LIBS marq::link marq_test_alloc_counter Threads::Threads)
