# chart: the SCXML interpreter (docs/chart.md). Loading with validation,
# the W3C algorithm, and the data models behind one interface: ECMAScript
# on one shared Duktape heap, and the null data model.
marq_add_room(chart
  SOURCES src/loader.cpp src/runtime.cpp src/ecmascript.cpp src/null_data_model.cpp src/vocabulary.cpp
  PUBLIC_DEPS marq::base nlohmann_json::nlohmann_json
  PRIVATE_DEPS pugixml::pugixml Duktape::duktape)
