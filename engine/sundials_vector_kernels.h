#pragma once
// Internal to engine/ (included by simulator.cc only; it exposes SUNDIALS types).
//
// Debian's SUNDIALS 6.4.1 packages are built without optimisation (the serial N_Vector
// kernels spill every operand to the stack: N_VWrmsNorm of 100 entries takes ~1.7 us), which
// makes CVODE's per-step vector work cost more than the model's own matrix products. The
// kernels here are the same operations, compiled with the project's flags through Eigen; they
// replace the function pointers of a serial vector, and CVODE's clones copy them.
#include <nvector/nvector_serial.h>

namespace adam {

void InstallOptimisedSerialKernels(N_Vector serial_vector);

}  // namespace adam
