# game: the hotspot engine's game server core (docs/hotspots.md): a game's
# charts, hotspots and teams read from the shared state, one chart instance
# per team x hotspot and the venue controllers on one loop, the thesis'
# vocabulary mapped onto the state, and each instance saved in the state
# after every macrostep. marq-gamed, marq chart run and marq bench game use it.
marq_add_room(game
  SOURCES src/layout.cpp src/game_config.cpp src/local_game_state.cpp src/state_operations.cpp
          src/state_vocabulary.cpp src/game_server.cpp
  PUBLIC_DEPS marq::base marq::chart marq::net
  PRIVATE_DEPS pugixml::pugixml)
