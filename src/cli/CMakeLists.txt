# The formtune program: main.cpp plus one <name>_command.cpp per subcommand.
file(GLOB FORMTUNE_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(formtune main.cpp interrupt.cpp ${FORMTUNE_COMMAND_SOURCES})
target_include_directories(formtune PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The top of docs/architecture.md: the reports (and through them every file
# format and numeric layer that is built).
target_link_libraries(formtune PRIVATE formtune::reports CLI11::CLI11 Threads::Threads)
set_target_properties(formtune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FORMTUNE_PROGRAM_DIR})
