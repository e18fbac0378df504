// rk::hdf5::File (sdk rotorkit/hdf5.hpp) on the HDF5 C library: every handle is owned by a
// small RAII wrapper that closes it, HDF5's own error printing is off (its failures become one
// rk::Error sentence naming the file and the cause), in-memory files use the core driver without
// a backing store, files on disk are written as PATH.partial and renamed into place.
#include "rotorkit/hdf5.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <variant>

#include <fcntl.h>
#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include "rotorkit/abi.hpp"
#include "rotorkit/error.hpp"

namespace rk::hdf5 {

namespace fs = std::filesystem;

namespace {

// One HDF5 identifier, closed with its own close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_, close_ = o.close_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Close now, reporting whether HDF5 could (a file's last data is written at its close).
  bool close() {
    const bool ok = id_ < 0 || close_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }

 private:
  void reset() {
    if (id_ >= 0) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

void quiet_library() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

// The innermost message on HDF5's error stack (what went wrong first), or a general sentence.
std::string library_cause() {
  std::string cause;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        auto* out = static_cast<std::string*>(data);
        if (n == 0 && e && e->desc) *out = e->desc;
        return 0;
      },
      &cause);
  H5Eclear2(H5E_DEFAULT);
  return cause.empty() ? "the HDF5 library reported an error" : cause;
}

Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

std::atomic<long> memory_files{0};

}  // namespace

struct File::Impl {
  Handle file;
  fs::path path, partial;  // empty for an in-memory file
  std::string name;        // for messages

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("cannot write the HDF5 file {}: {}{}", name, what.empty() ? "" : what + ": ", library_cause()));
  }
  void check(herr_t r, const std::string& what) const {
    if (r < 0) fail(what);
  }
  Handle checked(hid_t id, Handle::Closer close, const std::string& what) const {
    if (id < 0) fail(what);
    return Handle(id, close);
  }
  void require_open() const {
    if (!file.valid()) throw Error(fmt::format("internal: the HDF5 file {} is closed", name), ExitCode::internal_error);
  }

  // Groups on the way to a new object are made.
  Handle link_properties() const {
    Handle p = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, "link properties");
    check(H5Pset_create_intermediate_group(p.get(), 1), "link properties");
    return p;
  }

  void dataset(const std::string& path, hid_t type, const std::vector<hsize_t>& dims, const void* data, hid_t memtype = -1) {
    require_open();
    const std::string what = "dataset '" + path + "'";
    Handle space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, what);
    Handle lcpl = link_properties();
    Handle set = checked(H5Dcreate2(file.get(), path.c_str(), type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose, what);
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;
    if (count > 0) check(H5Dwrite(set.get(), memtype < 0 ? type : memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
  }

  void attribute(const std::string& object, const std::string& name_, hid_t type, hid_t space, const void* data) {
    require_open();
    const std::string what = "attribute '" + name_ + "' of '" + object + "'";
    Handle obj = checked(H5Oopen(file.get(), object.c_str(), H5P_DEFAULT), H5Oclose, what);
    if (H5Aexists(obj.get(), name_.c_str()) > 0) check(H5Adelete(obj.get(), name_.c_str()), what);
    Handle a = checked(H5Acreate2(obj.get(), name_.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, what);
    check(H5Awrite(a.get(), type, data), what);
  }
};

File::File() : impl_(std::make_unique<Impl>()) {
  quiet_library();
  impl_->name = fmt::format("(in memory {} of process {})", ++memory_files, ::getpid());
  Handle fapl = impl_->checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
  impl_->check(H5Pset_fapl_core(fapl.get(), 1 << 16, 0), "the in-memory driver");
  impl_->file = impl_->checked(H5Fcreate(impl_->name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, "");
  text_attribute("/", "rotorkit_version", ROTORKIT_VERSION);
}

File::File(const fs::path& path) : impl_(std::make_unique<Impl>()) {
  quiet_library();
  impl_->path = path;
  impl_->partial = path.string() + ".partial";
  impl_->name = path.string();
  // The cause of a path that cannot be written, in the system's words (HDF5 only says it failed).
  const int fd = ::open(impl_->partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(fmt::format("cannot write the HDF5 file {}: {}", path.string(), std::strerror(errno)));
  ::close(fd);
  try {
    impl_->file = impl_->checked(H5Fcreate(impl_->partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "");
    text_attribute("/", "rotorkit_version", ROTORKIT_VERSION);
  } catch (...) {
    impl_->file.close();
    std::error_code ec;
    fs::remove(impl_->partial, ec);
    throw;
  }
}

File::~File() {
  if (!impl_) return;
  impl_->file.close();
  if (!impl_->partial.empty()) {
    std::error_code ec;
    fs::remove(impl_->partial, ec);  // a file not closed: never left behind half written
  }
}

void File::matrix(const std::string& path, const Eigen::MatrixXd& A) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> R = A;
  impl_->dataset(path, H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(A.rows()), static_cast<hsize_t>(A.cols())}, R.data());
}

void File::matrices(const std::string& path, const std::vector<Eigen::MatrixXd>& As) {
  const Eigen::Index rows = As.empty() ? 0 : As.front().rows(), cols = As.empty() ? 0 : As.front().cols();
  std::vector<double> data;
  data.reserve(As.size() * static_cast<std::size_t>(rows * cols));
  for (const auto& A : As) {
    if (A.rows() != rows || A.cols() != cols)
      throw Error(fmt::format("internal: the matrices of HDF5 dataset '{}' differ in size", path), ExitCode::internal_error);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) data.push_back(A(i, j));
  }
  impl_->dataset(path, H5T_NATIVE_DOUBLE, {As.size(), static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)}, data.data());
}

void File::reals(const std::string& path, const std::vector<double>& values) {
  impl_->dataset(path, H5T_IEEE_F64LE, {values.size()}, values.data(), H5T_NATIVE_DOUBLE);
}

void File::integers(const std::string& path, const std::vector<long>& values) {
  static_assert(sizeof(long) == 8);
  impl_->dataset(path, H5T_STD_I64LE, {values.size()}, values.data(), H5T_NATIVE_LONG);
}

void File::strings(const std::string& path, const std::vector<std::string>& values) {
  std::vector<const char*> p;
  p.reserve(values.size());
  for (const auto& s : values) p.push_back(s.c_str());
  Handle t = string_type();
  impl_->dataset(path, t.get(), {values.size()}, p.data());
}

void File::table(const std::string& group, const Table& table) {
  impl_->require_open();
  {
    Handle lcpl = impl_->link_properties();
    Handle g = impl_->checked(H5Gcreate2(impl_->file.get(), group.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                              "group '" + group + "'");
  }
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    bool text = false, real = false;
    for (const auto& row : table.rows) {
      if (row.size() != table.columns.size())
        throw Error(fmt::format("internal: table {} has a row of {} cells for {} columns", table.name, row.size(), table.columns.size()),
                    ExitCode::internal_error);
      text = text || std::holds_alternative<std::string>(row[c]);
      real = real || std::holds_alternative<double>(row[c]);
    }
    std::string name = table.columns[c];
    for (char& ch : name)
      if (ch == '/') ch = '_';
    if (name.empty() || name == ".") name = fmt::format("column_{}", c + 1);
    const std::string path = group + "/" + name;
    if (text) {
      std::vector<std::string> v;
      for (const auto& row : table.rows) {
        const auto& x = row[c];
        if (auto d = std::get_if<double>(&x)) v.push_back(fmt::format("{}", *d));
        else if (auto i = std::get_if<long>(&x)) v.push_back(std::to_string(*i));
        else v.push_back(std::get<std::string>(x));
      }
      strings(path, v);
    } else if (real) {
      std::vector<double> v;
      for (const auto& row : table.rows) {
        const auto& x = row[c];
        v.push_back(std::holds_alternative<double>(x) ? std::get<double>(x) : static_cast<double>(std::get<long>(x)));
      }
      reals(path, v);
    } else {
      std::vector<long> v;
      for (const auto& row : table.rows) v.push_back(std::get<long>(row[c]));
      integers(path, v);
    }
  }
  texts_attribute(group, "columns", table.columns);
}

bool File::exists(const std::string& path) const {
  impl_->require_open();
  // Each link on the way must exist before the next is asked about.
  std::size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string part = path.substr(0, pos);
    if (!part.empty() && part != "/" && H5Lexists(impl_->file.get(), part.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (pos == std::string::npos) return true;
  }
}

void File::remove(const std::string& path) {
  if (exists(path)) impl_->check(H5Ldelete(impl_->file.get(), path.c_str(), H5P_DEFAULT), "removing '" + path + "'");
}

void File::text_attribute(const std::string& object, const std::string& name, const std::string& value) {
  Handle t = string_type();
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const char* p = value.c_str();
  impl_->attribute(object, name, t.get(), space.get(), &p);
}

void File::texts_attribute(const std::string& object, const std::string& name, const std::vector<std::string>& values) {
  Handle t = string_type();
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  std::vector<const char*> p;
  for (const auto& s : values) p.push_back(s.c_str());
  impl_->attribute(object, name, t.get(), space.get(), p.data());
}

void File::real_attribute(const std::string& object, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  impl_->attribute(object, name, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void File::integer_attribute(const std::string& object, const std::string& name, long value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  impl_->attribute(object, name, H5T_NATIVE_LONG, space.get(), &value);
}

std::string File::bytes() {
  impl_->require_open();
  if (!impl_->partial.empty())
    throw Error(fmt::format("internal: bytes() of the HDF5 file {} on disk", impl_->name), ExitCode::internal_error);
  impl_->check(H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL), "flush");
  const ssize_t size = H5Fget_file_image(impl_->file.get(), nullptr, 0);
  if (size < 0) impl_->fail("its image");
  std::string out(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(impl_->file.get(), out.data(), out.size()) != size) impl_->fail("its image");
  return out;
}

void File::close() {
  if (impl_->partial.empty()) {
    impl_->file.close();
    return;
  }
  if (!impl_->file.close()) impl_->fail("closing it");
  std::error_code ec;
  fs::rename(impl_->partial, impl_->path, ec);
  if (ec) throw Error(fmt::format("cannot write the HDF5 file {}: {}", impl_->name, ec.message()));
  impl_->partial.clear();
}

}  // namespace rk::hdf5
