# The staff console (services/console): accounts, sessions, CSRF, the rate
# limit and bad input through ConsoleApp; the HTTP layer (libmicrohttpd) on
# loopback, with TLS from a provisioned venue; the configuration's errors.
if(NOT TARGET marq_console)
  return()
endif()
marq_add_test(test_console
  SOURCES test_console_app.cpp test_console_http.cpp test_console_config.cpp
  LIBS marq_console)
target_compile_definitions(test_console PRIVATE
  MARQ_CONSOLE_WEB_ROOT="${PROJECT_SOURCE_DIR}/services/console/web")
