// adam: the command-line front end. Subcommands are in commands.h; this file maps every error
// channel (docs/ARCHITECTURE.md, "Errors") to its exit code:
//   0 success, 1 analysis failure, 2 bad input or usage.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "engine/errors.h"
#include "inputs/input_error.h"
#include "outputs/result_file.h"
#include "tools/cli/command_line.h"
#include "tools/cli/commands.h"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    return adam::cli::Dispatch(args);
  } catch (const adam::cli::UsageError& e) {
    std::cerr << "adam: " << e.what() << "\n";
    return 2;
  } catch (const adam::InputError& e) {
    std::cerr << "adam: error: " << e.what() << "\n";
    return 2;
  } catch (const adam::OutputError& e) {
    // The result file is removed by now. HDF5 1.10 keeps a file whose close failed (a full
    // disk) in its list and crashes closing it again at exit (H5F__close_cb), so exit without
    // the exit handlers.
    std::cerr << "adam: results not written: " << e.what() << "\n";
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(1);
  } catch (const adam::NumericalError& e) {
    std::cerr << "adam: analysis failed: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "adam: failed: " << e.what() << "\n";
    return 1;
  }
}
