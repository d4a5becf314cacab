# Tests of firmware/net.
