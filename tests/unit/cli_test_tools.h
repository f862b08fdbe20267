// Running the elastosph program from a test: exit status and output.
#ifndef elastosph_tests_cli_test_tools_h
#define elastosph_tests_cli_test_tools_h

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace elastosph_test
{
  struct ProgramResult
  {
    int         status;
    std::string output; ///< stdout and stderr together
  };

  /// Run elastosph with @p args, feeding @p input on standard input; a
  /// non-empty @p environment replaces the whole environment (env -i).
  inline ProgramResult
  run_program(const std::string &args,
              const std::string &input       = "",
              const std::string &environment = "")
  {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("elastosph_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto in_file = dir / "stdin.prm";
    std::ofstream(in_file) << input;
    const std::string command =
      (environment.empty() ? std::string() : "env -i " + environment + " ") +
      std::string(ELASTOSPH_BINARY) + " " + args + " < " + in_file.string() +
      " 2>&1";
    FILE                  *pipe = popen(command.c_str(), "r");
    std::array<char, 4096> buffer;
    std::string            output;
    while (fgets(buffer.data(), buffer.size(), pipe))
      output += buffer.data();
    const int status = pclose(pipe);
    return {WEXITSTATUS(status), output};
  }
} // namespace elastosph_test

#endif
