#include <dlfcn.h>

#include <deal.II/base/mpi.h>

#include "fem_ref/fem.h"

namespace memdem::fem_ref {

namespace {

/// The FEM's results must not depend on the thread count. A threaded BLAS behind libblas.so.3 (OpenBLAS, BLIS,
/// MKL) splits its sums by thread: with OpenBLAS the modal omega0 of k6_dome_impact was 29.53191507403772 rad/s
/// with OMP_NUM_THREADS=1 and 29.531915074037787 with 2, and the DEM runs damped with it differed (issue 13,
/// 1.4). UMFPACK's dense kernels are BLAS too. So the BLAS runs on one thread; the FEM is serial per run anyway.
void pin_blas_to_one_thread() {
  using SetInt = void (*)(int);
  using SetLong = void (*)(long);
  for (const char* name : {"openblas_set_num_threads", "goto_set_num_threads", "MKL_Set_Num_Threads"})
    if (auto f = reinterpret_cast<SetInt>(::dlsym(RTLD_DEFAULT, name))) f(1);
  if (auto f = reinterpret_cast<SetLong>(::dlsym(RTLD_DEFAULT, "bli_thread_set_num_threads"))) f(1);
}

}  // namespace

struct Runtime::Impl {
  Impl(int& argc, char**& argv) : mpi(argc, argv, 1) { pin_blas_to_one_thread(); }
  dealii::Utilities::MPI::MPI_InitFinalize mpi;  ///< one thread per rank: the FEM is serial per run
};

Runtime::Runtime(int& argc, char**& argv) : impl_(std::make_unique<Impl>(argc, argv)) {}
Runtime::~Runtime() = default;

}  // namespace memdem::fem_ref
