#pragma once
// The system calls behind durable output, each checked: whole writes (sequential or at an
// offset), fsync of a file or a folder, and a rename made durable by fsyncing the folders it
// changed. Every failure throws IoError naming the path and the OS error. The staged file and
// folder classes are built on these; nothing else in Granary renames or fsyncs.

#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace granary::durable {

/// Writes all `bytes` at the descriptor's current offset, retrying short writes and EINTR.
void write_all(int fd, const void* data, std::size_t bytes, const std::filesystem::path& path);
/// Writes all `bytes` at `offset` (pwrite); the descriptor's offset does not move.
void write_all_at(int fd, const void* data, std::size_t bytes, std::uint64_t offset,
                  const std::filesystem::path& path);
/// fsync of an open file: its data and size are on disk when this returns.
void sync_file(int fd, const std::filesystem::path& path);
/// Starts writing the file's dirty pages to disk without waiting for them (sync_file_range),
/// so that a later sync_file() finds less left to do while the caller keeps working.
void start_writeback(int fd, const std::filesystem::path& path);
/// fsync of a folder, so that the names created, renamed or removed in it are on disk.
void sync_folder(const std::filesystem::path& folder);
/// syncfs of the filesystem holding `root`: every file and folder under `root` is on disk when
/// this returns. One flush for them all: an fsync per file costs a flush each (several ms).
void sync_filesystem_of(const std::filesystem::path& root);
/// Renames `from` to `to` (replacing a file there), without flushing anything.
void rename_file(const std::filesystem::path& from, const std::filesystem::path& to);
/// Renames `from` to `to`, then fsyncs the folder holding `to` (and the one that held `from`,
/// if another), so that the new name survives a crash.
void rename_durably(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace granary::durable
