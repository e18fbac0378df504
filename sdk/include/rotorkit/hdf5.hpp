#pragma once
// HDF5 files for results that other programs read (h5py, MATLAB, ParaView): matrices at full
// precision with their labels as string datasets, tables as one dataset per column, metadata as
// attributes. Implemented in the kernel on the HDF5 C library (Debian libhdf5-dev), which
// plugins never see. Layout conventions: docs/hdf5_layout.md.
//
// A plugin builds the file in memory and hands its bytes to the output sink
// (ctx.output().write_file("name.h5", file.bytes())), which writes it like any other file; the
// kernel's output folder writes results.h5 on disk through the same class.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/analysis.hpp"

namespace rk::hdf5 {

class File {
 public:
  // A file built in memory: bytes() gives its image.
  File();
  // A file on disk, written as PATH.partial and renamed to PATH by close(), so no reader ever sees
  // half a file; a file not closed is removed. A path that cannot be written throws rk::Error
  // "cannot write the HDF5 file PATH: CAUSE".
  explicit File(const std::filesystem::path& path);
  ~File();
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  // Datasets, by path from the root ("K", "tables/modes/freq_hz"); groups on the way are made.
  // A matrix is a 2-D float64 dataset of shape (rows, columns), as numpy shows it.
  void matrix(const std::string& path, const Eigen::MatrixXd& A);
  // Matrices of one size as a 3-D float64 dataset (count, rows, columns).
  void matrices(const std::string& path, const std::vector<Eigen::MatrixXd>& As);
  void reals(const std::string& path, const std::vector<double>& values);
  void integers(const std::string& path, const std::vector<long>& values);
  // Variable-length UTF-8 strings (h5py: dataset.asstr()[()]).
  void strings(const std::string& path, const std::vector<std::string>& values);
  // A table: a group with one dataset per column (float64, int64 or strings; a column mixing
  // integers and reals is float64, one with any text is strings) and the attribute "columns",
  // the column names in order. A '/' in a column name becomes '_' in its dataset's name.
  void table(const std::string& group, const Table& table);
  bool exists(const std::string& path) const;
  // Removes a dataset or group (and what it holds) if there is one.
  void remove(const std::string& path);

  // Attributes of the root ("/"), a group or a dataset.
  void text_attribute(const std::string& object, const std::string& name, const std::string& value);
  void texts_attribute(const std::string& object, const std::string& name, const std::vector<std::string>& values);
  void real_attribute(const std::string& object, const std::string& name, double value);
  void integer_attribute(const std::string& object, const std::string& name, long value);

  // In-memory file: the finished file's bytes (the file stays open for more).
  std::string bytes();
  // File on disk: close it and rename it into place.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rk::hdf5
