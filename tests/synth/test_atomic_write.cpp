// synth/core/atomic_write.h: a write replaces a regular file whole, goes through symbolic links to their target, and
// refuses to replace what is not a regular file (a FIFO, a folder) with a message naming the path; nothing is left
// beside it. FIFOs and links are made in a temporary folder: a real device node would be replaced if this failed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <sys/stat.h>

#include "synth/core/atomic_write.h"
#include "synth/core/byte_reader.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

std::string text_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::size_t entries(const std::string& dir) { return std::size_t(std::distance(fs::directory_iterator(dir), {})); }

TEST(AtomicWrite, ReplacesARegularFileWholeAndLeavesNothingBeside) {
  TempDir dir;
  dir.write("out.txt", "old");
  synth::write_file_atomically(dir.file("out.txt"), std::string_view("new text"));
  EXPECT_EQ(text_of(dir.file("out.txt")), "new text");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(AtomicWrite, AFifoIsRefusedAndStaysAFifo) {
  TempDir dir;
  const std::string fifo = dir.file("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const synth::FormatError e = expect_format_error([&] { synth::write_file_atomically(fifo, std::string_view("x")); });
  EXPECT_EQ(e.file(), fifo);
  EXPECT_EQ(e.found(), "a FIFO");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(entries(dir.path()), 1u);
  expect_format_error([&] { synth::require_regular_or_new(fifo); });
}

TEST(AtomicWrite, AFolderIsRefused) {
  TempDir dir;
  fs::create_directory(dir.file("sub"));
  const synth::FormatError e = expect_format_error([&] { synth::write_file_atomically(dir.file("sub"), std::string_view("x")); });
  EXPECT_EQ(e.found(), "a folder");
  EXPECT_TRUE(fs::is_directory(dir.file("sub")));
}

TEST(AtomicWrite, WritesThroughAChainOfLinksToTheirTarget) {
  TempDir dir;
  fs::create_directory(dir.file("real"));
  dir.write("real/target.txt", "old");
  fs::create_symlink("real/target.txt", dir.file("first"));  // relative to the link's folder
  fs::create_symlink(dir.file("first"), dir.file("second"));  // absolute
  synth::write_file_atomically(dir.file("second"), std::string_view("through"));
  EXPECT_TRUE(fs::is_symlink(dir.file("second")));
  EXPECT_TRUE(fs::is_symlink(dir.file("first")));
  EXPECT_EQ(text_of(dir.file("real/target.txt")), "through");
  EXPECT_EQ(entries(dir.file("real")), 1u);
  // A dangling link makes its target.
  fs::create_symlink("real/new.txt", dir.file("dangling"));
  synth::write_file_atomically(dir.file("dangling"), std::string_view("made"));
  EXPECT_EQ(text_of(dir.file("real/new.txt")), "made");
  EXPECT_TRUE(fs::is_symlink(dir.file("dangling")));
}

TEST(AtomicWrite, ALinkToAFifoOrALoopOfLinksIsRefused) {
  TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("pipe").c_str(), 0600), 0);
  fs::create_symlink(dir.file("pipe"), dir.file("to_pipe"));
  EXPECT_EQ(expect_format_error([&] { synth::require_regular_or_new(dir.file("to_pipe")); }).found(), "a FIFO");
  fs::create_symlink(dir.file("b"), dir.file("a"));
  fs::create_symlink(dir.file("a"), dir.file("b"));
  EXPECT_EQ(expect_format_error([&] { synth::write_file_atomically(dir.file("a"), std::string_view("x")); }).found(),
            "a loop of symbolic links");
  EXPECT_TRUE(fs::is_fifo(dir.file("pipe")));
}

// Readers refuse what is not a regular file too: a FIFO given as a model file would block them for ever.
TEST(AtomicWrite, ReadersRefuseAFifoRatherThanBlock) {
  TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("points3D.bin").c_str(), 0600), 0);
  EXPECT_EQ(synth::non_regular_kind(dir.file("points3D.bin")), "a FIFO");
  EXPECT_EQ(expect_format_error([&] { synth::ByteReader in(dir.file("points3D.bin")); }).found(), "a FIFO");
  EXPECT_EQ(synth::non_regular_kind(dir.file("none")), "");
}

}  // namespace
}  // namespace sppnet::test
