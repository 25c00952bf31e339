#pragma once
// Which items of an ordered list one process runs: -frames a:b, then -shard i/n of that, with
// overlap items before a sequence chunk (run to warm the tracking up, their results discarded).

#include <cstddef>
#include <string>

namespace autopose {
namespace tools {

/** \brief A half-open range [begin, end) of positions in the expanded list (0-based). */
struct ItemRange
{
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t
  size () const
  {
    return end - begin;
  }
};

/** \brief -shard i/n: chunk i (1-based, 1..n) of n contiguous chunks. */
struct Shard
{
  int index = 1;
  int count = 1;
};

/** \brief Parses "i/n" (1 <= i <= n <= 100000).
  * \throws InputError naming -shard, the value and what would be right */
Shard
parseShard (const std::string& text);

/** \brief Parses -frames "a:b" over a list of total items: positions a (0-based, inclusive) to b
  * (exclusive), as a Python slice; "a:" runs to the end, ":b" from the start. Negative values are
  * refused, b is clipped to total.
  * \throws InputError when the text is not of that form or a >= b after clipping */
ItemRange
parseFrameRange (const std::string& text, std::size_t total);

/** \brief Chunk shard.index of shard.count of range: sizes differ by at most one, the first
  * chunks are the larger; a chunk may be empty when there are fewer items than chunks. */
ItemRange
shardOf (const ItemRange& range, const Shard& shard);

/** \brief What a process of a sequence runs: its chunk, and before it up to overlap items of the
  * previous chunk (never before range_begin, the start of the whole selection), posed only to warm
  * the tracking up and then discarded. */
struct SequenceChunk
{
  ItemRange kept;            ///< the items whose results this process writes
  std::size_t run_begin = 0; ///< first item posed (kept.begin - overlap, or range_begin)
  /** Items posed before kept.begin, whose results are discarded. */
  std::size_t
  overlap () const
  {
    return kept.begin - run_begin;
  }
};

/** \brief The chunk of shard in range, preceded by up to overlap items. */
SequenceChunk
sequenceChunk (const ItemRange& range, const Shard& shard, std::size_t overlap);

} // namespace tools
} // namespace autopose
