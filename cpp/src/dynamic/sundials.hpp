// RAII handles for the SUNDIALS objects of one dynamic run, and IDA's return flags as text.
// Internal to the kernel (not installed with the public headers).
#pragma once

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <Eigen/Core>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace orthograsp::dynamic {

using MapVec = Eigen::Map<Eigen::VectorXd>;

struct Context {
  SUNContext ctx = nullptr;
  Context() {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  }
  ~Context() { SUNContext_Free(&ctx); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

struct Vector {
  N_Vector v = nullptr;
  Vector(long n, SUNContext ctx) : v(N_VNew_Serial(n, ctx)) {
    if (!v) throw std::runtime_error("N_VNew_Serial failed");
  }
  ~Vector() { N_VDestroy(v); }
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  MapVec map() { return MapVec(N_VGetArrayPointer(v), N_VGetLength(v)); }
};

struct IdaMemory {
  void* mem = nullptr;
  explicit IdaMemory(SUNContext ctx) : mem(IDACreate(ctx)) {
    if (!mem) throw std::runtime_error("IDACreate failed");
  }
  ~IdaMemory() { IDAFree(&mem); }
  IdaMemory(const IdaMemory&) = delete;
  IdaMemory& operator=(const IdaMemory&) = delete;
};

struct LinearSystem {
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  LinearSystem() = default;
  ~LinearSystem() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
  }
  LinearSystem(const LinearSystem&) = delete;
  LinearSystem& operator=(const LinearSystem&) = delete;
};

// IDA's name of a return flag (e.g. "IDA_CONV_FAIL"). IDAGetReturnFlagName returns a
// string it allocated with malloc: copy it and free it here.
inline std::string ida_flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string text = name ? std::string(name) : "IDA flag " + std::to_string(flag);
  std::free(name);
  return text;
}

// Throws for a failed IDA call, naming the call and the flag.
inline void check_flag(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string(call) + " failed: " + ida_flag_name(flag));
}

}  // namespace orthograsp::dynamic
