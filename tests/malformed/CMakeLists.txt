# Malformed-input suite: generate_malformed writes a fixed set of bad point-cloud files, and
# test_malformed checks that `scantour info` rejects each with exit code 1 and a message.
add_executable(generate_malformed generate_malformed.cpp)
scantour_warnings(generate_malformed)

scantour_test(test_malformed SOURCES test_malformed.cpp)
target_compile_definitions(test_malformed PRIVATE
  SCANTOUR_MALFORMED_GEN="$<TARGET_FILE:generate_malformed>")
add_dependencies(test_malformed scantour_cli generate_malformed)

# The second table: commands, options and scenarios (test_commands runs the CLI on each case).
scantour_test(test_commands SOURCES test_commands.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_commands scantour_cli)
