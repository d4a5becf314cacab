# The device program's rooms, in data-flow order. Each room is one static
# library; rooms see each other only through include/marq/<room>/ headers.
add_subdirectory(base)
add_subdirectory(capture)
add_subdirectory(track)
add_subdirectory(gfx)
add_subdirectory(synth)
add_subdirectory(hal)
add_subdirectory(app)
add_subdirectory(link)
add_subdirectory(net)
add_subdirectory(chart)
add_subdirectory(game)
add_subdirectory(cli)
