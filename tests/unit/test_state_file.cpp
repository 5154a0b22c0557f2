// State files: bit-for-bit round trip, the XDMF beside them, atomic
// replacement, and clear refusal of files that are not ours or are damaged.
#include <hdf5.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "geometry/torus.h"
#include "io/hdf5_file.h"
#include "io/state_file.h"
#include "packing/lattice.h"

using namespace ohm;
namespace fs = std::filesystem;

namespace {
Domain notched_lattice() {
  LatticeParameters p;
  p.spacing = 1e-4;
  p.arrangement = Arrangement::fcc;
  auto bar = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  auto ring = std::make_shared<Torus>(Vec3(0, 0, 2.5e-3), 2, 1e-3, 0.5e-3);
  p.shape = std::make_shared<Difference>(bar, ring);
  p.material.name = "AISI 304L";
  p.material.resistivity = 0.73e-6;
  p.material.density = 7900;
  return make_lattice(p);
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("ohmdem_test_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const char* name) const { return (path / name).string(); }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

TEST_CASE("save then load gives back the domain bit for bit") {
  const TempDir dir;
  const Domain d = notched_lattice();
  const std::string path = dir.file("notched.h5");
  save_domain(d, path);
  const Domain e = load_domain(path);
  CHECK(e.x == d.x);
  CHECK(e.y == d.y);
  CHECK(e.z == d.z);
  CHECK(e.radius == d.radius);
  CHECK(e.material == d.material);
  CHECK(e.bonds.first == d.bonds.first);
  CHECK(e.bonds.second == d.bonds.second);
  CHECK(e.bonds.length == d.bonds.length);
  CHECK(e.bonds.offset == d.bonds.offset);
  CHECK(e.bonds.neighbor == d.bonds.neighbor);
  CHECK(e.bond_tolerance == d.bond_tolerance);
  CHECK(e.container_volume == d.container_volume);
  CHECK(e.container_bounds.min == d.container_bounds.min);
  CHECK(e.container_bounds.max == d.container_bounds.max);
  REQUIRE(e.materials.size() == 1);
  CHECK(e.materials[0].name == "AISI 304L");
  CHECK(e.materials[0].resistivity == 0.73e-6);
  CHECK(std::isnan(e.materials[0].young));
  // Saving the loaded domain again writes the same data.
  const std::string again = dir.file("again.h5");
  save_domain(e, again);
  const Domain f = load_domain(again);
  CHECK(f.x == d.x);
  CHECK(f.bonds.length == d.bonds.length);
}

TEST_CASE("the XDMF file beside the state names its datasets and sizes") {
  const TempDir dir;
  const Domain d = notched_lattice();
  save_domain(d, dir.file("s.h5"));
  const std::string xml = slurp(dir.file("s.xmf"));
  CHECK(xml.find("<Xdmf Version=\"3.0\">") != std::string::npos);
  CHECK(xml.find("s.h5:/elements/position") != std::string::npos);
  CHECK(xml.find("s.h5:/bonds/pairs") != std::string::npos);
  CHECK(xml.find("NumberOfElements=\"" + std::to_string(d.count()) + "\"") != std::string::npos);
  CHECK(xml.find("NumberOfElements=\"" + std::to_string(d.bond_count()) + "\"") != std::string::npos);
  // No temporaries left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    ++files;
    CHECK(entry.path().string().find(".partial-") == std::string::npos);
  }
  CHECK(files == 2);
}

TEST_CASE("a failed save leaves the good file where it was") {
  const TempDir dir;
  const Domain d = notched_lattice();
  const std::string path = dir.file("good.h5");
  save_domain(d, path);
  const std::string before = slurp(path);
  // Make the save fail: its XDMF target is now a folder. The state file
  // must stay as it was, and no temporary may be left.
  fs::remove(dir.file("good.xmf"));
  fs::create_directories(dir.file("good.xmf"));
  CHECK_THROWS_AS(save_domain(d, path), FileError);
  CHECK(slurp(path) == before);
  for (const auto& entry : fs::directory_iterator(dir.path))
    CHECK(entry.path().string().find(".partial-") == std::string::npos);
  CHECK_THROWS_WITH(save_domain(d, dir.file("no/such/folder/x.h5")), Catch::Contains("does not exist"));
}

TEST_CASE("files that are not ohmdem states, or are damaged, are refused with a clear error") {
  const TempDir dir;
  const Domain d = notched_lattice();
  const std::string good = dir.file("good.h5");
  save_domain(d, good);

  SECTION("missing file") {
    CHECK_THROWS_WITH(load_domain(dir.file("missing.h5")), Catch::Contains("not an HDF5 file"));
  }
  SECTION("text file") {
    std::ofstream(dir.file("text.h5")) << "hello\n";
    CHECK_THROWS_WITH(load_domain(dir.file("text.h5")), Catch::Contains("not an HDF5 file"));
  }
  SECTION("HDF5 file from another program") {
    h5::File f = h5::File::create(dir.file("other.h5"));
    f.write("/data", std::vector<double>{1, 2, 3}, {3});
    f.close();
    CHECK_THROWS_WITH(load_domain(dir.file("other.h5")), Catch::Contains("not a valid ohmdem state file"));
  }
  SECTION("truncated file") {
    const std::string bytes = slurp(good);
    std::ofstream(dir.file("cut.h5"), std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size() / 2));
    CHECK_THROWS_AS(load_domain(dir.file("cut.h5")), FileError);
  }
  SECTION("flipped bytes inside the radius data: the checksum catches them") {
    haddr_t chunk_address = 0;
    {
      const h5::File f = h5::File::open_read(good);
      h5::Handle set(H5Dopen2(f.id(), "/elements/radius", H5P_DEFAULT), H5Dclose);
      h5::Handle space(H5Dget_space(set.get()), H5Sclose);
      hsize_t offset[1], size = 0;
      unsigned mask = 0;
      REQUIRE(H5Dget_chunk_info(set.get(), space.get(), 0, offset, &mask, &chunk_address, &size) >= 0);
      REQUIRE(size > 64);
    }
    std::string bytes = slurp(good);
    for (int k = 16; k < 24; ++k) bytes[chunk_address + k] ^= 0x5a;
    std::ofstream(dir.file("flipped.h5"), std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size()));
    CHECK_THROWS_WITH(load_domain(dir.file("flipped.h5")), Catch::Contains("checksum failed"));
  }
  SECTION("inconsistent data: a bond to an element that does not exist") {
    const Domain e = load_domain(good);
    h5::File f = h5::File::create(dir.file("bad_bond.h5"));
    std::vector<double> pos(3 * e.count());
    for (std::size_t i = 0; i < e.count(); ++i) pos[3 * i] = e.x[i];
    f.write("/elements/position", pos, {e.count(), 3});
    f.write("/elements/radius", e.radius, {e.count()});
    f.write("/elements/material", e.material, {e.count()});
    f.write("/bonds/pairs", std::vector<std::int64_t>{0, static_cast<std::int64_t>(e.count())}, {1, 2});
    f.write("/bonds/length", std::vector<double>{1e-4}, {1});
    f.write("/materials/0/id", std::vector<std::int32_t>{0}, {1});
    f.attribute("/materials/0", "name", std::string("m"));
    for (const char* key : {"density", "young", "poisson", "resistivity", "specific_heat", "conductivity"})
      f.attribute("/materials/0", key, Material::unset);
    f.attribute("/", "format", std::string(state_format));
    f.attribute("/", "format_version", 1.0);
    f.attribute("/", "bond_tolerance", 1e-3);
    f.attribute("/", "container_min", std::vector<double>{0, 0, 0});
    f.attribute("/", "container_max", std::vector<double>{1, 1, 1});
    f.attribute("/", "container_volume", 1.0);
    f.close();
    CHECK_THROWS_WITH(load_domain(dir.file("bad_bond.h5")), Catch::Contains("invalid elements"));
  }
}
