#pragma once
// The plugin descriptor: the one thing a plugin library exports. The loader reads it as plain
// data (no plugin function runs) and refuses a library whose ABI does not match the kernel's.
#include <cstdint>

#include <Eigen/Core>
#include <boost/version.hpp>
#include <spdlog/version.h>

#define ROTORKIT_VERSION "0.1.0"
#define ROTORKIT_ABI_MAJOR 3
#define ROTORKIT_ABI_MINOR 0

#define RK_STR_(x) #x
#define RK_STR(x) RK_STR_(x)

#if defined(__clang__)
#define RK_ABI_COMPILER "clang-" RK_STR(__clang_major__)
#elif defined(__GNUC__)
#define RK_ABI_COMPILER "gcc-" RK_STR(__GNUC__)
#else
#define RK_ABI_COMPILER "unknown-compiler"
#endif

#if defined(_GLIBCXX_RELEASE)
#define RK_ABI_STDLIB "libstdc++-" RK_STR(_GLIBCXX_RELEASE) "-cxx11abi" RK_STR(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define RK_ABI_STDLIB "libc++-" RK_STR(_LIBCPP_VERSION)
#else
#define RK_ABI_STDLIB "unknown-stdlib"
#endif

#if defined(NDEBUG)
#define RK_ABI_BUILD "release"
#else
#define RK_ABI_BUILD "debug"
#endif

// Everything that changes the layout of a type crossing the plugin boundary (std::string,
// std::vector, Eigen matrices, spdlog loggers) belongs in this tag.
#define ROTORKIT_ABI_TAG                                                                       \
  RK_ABI_COMPILER ";" RK_ABI_STDLIB ";" RK_ABI_BUILD ";eigen-" RK_STR(EIGEN_WORLD_VERSION) "." \
      RK_STR(EIGEN_MAJOR_VERSION) "." RK_STR(EIGEN_MINOR_VERSION) ";boost-" RK_STR(BOOST_VERSION) \
      ";spdlog-" RK_STR(SPDLOG_VER_MAJOR) "." RK_STR(SPDLOG_VER_MINOR)

namespace rk {

class Registry;

inline constexpr std::uint64_t plugin_magic = 0x524f544f524b4954ull;  // "ROTORKIT"

// Plain data, standard layout, no virtuals: readable before any plugin code runs.
struct PluginDescriptor {
  std::uint64_t magic;
  std::uint32_t abi_major;
  std::uint32_t abi_minor;
  const char* abi_tag;
  const char* plugin_name;
  const char* plugin_version;
  void (*register_all)(Registry&);
};

// The kernel's own tag, compiled into librotorkit (what plugins are compared against).
const char* kernel_abi_tag();

}  // namespace rk
