// Matrix sources (inputs/matrix_source.h): CSV and HDF5 files read directly, and the number
// format that makes written files read back bit for bit.
#include "inputs/matrix_source.h"

#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "inputs/input_error.h"

namespace adam {
namespace {

namespace fs = std::filesystem;

class MatrixSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() / ("adam_matrix_source_" + test + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteFile(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  fs::path dir_;
  const SourceOrigin origin_{"deck.yaml:3:9", "structure.mass"};
};

TEST_F(MatrixSourceTest, FormatRoundTripIsShortestExactText) {
  EXPECT_EQ(FormatRoundTrip(0.1), "0.1");
  EXPECT_EQ(FormatRoundTrip(-2.5e-300), "-2.5e-300");
  EXPECT_EQ(FormatRoundTrip(1.0 / 3.0), "0.3333333333333333");  // 16 digits suffice
  EXPECT_EQ(FormatRoundTrip(0.1 + 0.2), "0.30000000000000004");  // 17 are needed
  // Random doubles over many decades: the text must parse back to the same bits.
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int n = 0; n < 10000; ++n) {
    const double value = std::ldexp(mantissa(random), exponent(random));
    EXPECT_EQ(std::strtod(FormatRoundTrip(value).c_str(), nullptr), value) << value;
  }
  const double smallest = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(std::strtod(FormatRoundTrip(smallest).c_str(), nullptr), smallest);
}

TEST_F(MatrixSourceTest, CsvMatrixSkipsCommentsBlankLinesAndCarriageReturns) {
  const std::string path = WriteFile("m.csv", "# M [kg]\r\n1, 2.5 ,-3\r\n\r\n  4,5e-1,+6\r\n");
  const Eigen::MatrixXd dut = ReadCsvMatrix(path, origin_);
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 2.5, -3, 4, 0.5, 6;
  EXPECT_EQ(dut, expected);
}

TEST_F(MatrixSourceTest, CsvMatrixErrorsNameFileLineColumnAndKey) {
  const std::string path = WriteFile("m.csv", "1, 2\n3, inf\n");
  try {
    ReadCsvMatrix(path, origin_);
    ADD_FAILURE() << "inf accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              path + ":2:4: structure.mass: value 2 must be a finite number; found 'inf'");
  }
  const std::string empty = WriteFile("e.csv", "# nothing\n");
  try {
    ReadCsvMatrix(empty, origin_);
    ADD_FAILURE() << "empty file accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), empty + ": structure.mass: the file holds no matrix rows");
  }
}

TEST_F(MatrixSourceTest, AeroTableCsvRoundTripsAndReportsMissingElements) {
  AeroTable table;
  table.reduced_frequencies = {0.0, 0.1, 1.0 / 3.0};
  for (double k : table.reduced_frequencies) {
    Eigen::MatrixXcd q(2, 3);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 3; ++j) q(i, j) = {std::sqrt(2.0 + i + k) * (j + 1), -k / (i + j + 1.0)};
    }
    table.matrices.push_back(q);
  }
  const std::string path = (dir_ / "q.csv").string();
  WriteCsvAeroTable(path, table, "test");
  const AeroTable dut = ReadCsvAeroTable(path, 2, 3, origin_);
  EXPECT_EQ(dut.reduced_frequencies, table.reduced_frequencies);
  ASSERT_EQ(dut.matrices.size(), 3u);
  for (size_t n = 0; n < 3; ++n) EXPECT_EQ(dut.matrices[n], table.matrices[n]) << n;

  // Read as a 2x4 table, every k lacks column 4.
  try {
    ReadCsvAeroTable(path, 2, 4, origin_);
    ADD_FAILURE() << "missing column accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              path + ": structure.mass: no entry for k = 0, i = 1, j = 4 (expected every "
                     "element of a 2x4 matrix at every k)");
  }
}

TEST_F(MatrixSourceTest, ParsesHdf5ReferencesAtTheLastColon) {
  Hdf5Reference dut;
  ASSERT_TRUE(ParseHdf5Reference("data/model.h5:/structure/M", &dut));
  EXPECT_EQ(dut.file, "data/model.h5");
  EXPECT_EQ(dut.object, "/structure/M");
  ASSERT_TRUE(ParseHdf5Reference("C:/x/model.h5:/M", &dut));
  EXPECT_EQ(dut.file, "C:/x/model.h5");
  EXPECT_FALSE(ParseHdf5Reference("model.h5", &dut));
  EXPECT_FALSE(ParseHdf5Reference("model.h5:M", &dut));
  EXPECT_FALSE(ParseHdf5Reference(":/M", &dut));
}

TEST_F(MatrixSourceTest, ReadsHdf5IntegerDatasetInRowMajorOrder) {
  const std::string path = (dir_ / "m.h5").string();
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[2] = {2, 3};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t set = H5Dcreate2(file, "/K", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT);
  const int values[6] = {1, 2, 3, 4, 5, 6};
  H5Dwrite(set, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(file);
  const Eigen::MatrixXd dut = ReadHdf5Matrix(path, "/K", origin_);
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(dut, expected);
  try {
    ReadHdf5AeroTable(path, "/", origin_);
    ADD_FAILURE() << "a group without real/imag accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "deck.yaml:3:9: structure.mass: no dataset '/real' in HDF5 file '" + path + "'");
  }
}

}  // namespace
}  // namespace adam
