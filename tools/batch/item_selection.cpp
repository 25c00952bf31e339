#include "batch/item_selection.h"

#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace autopose {
namespace tools {
namespace {

/** A whole non-negative integer of the whole text, else false. */
bool
parseCount (const std::string& text, long long& value)
{
  if (text.empty () || text.find_first_not_of ("0123456789") != std::string::npos || text.size () > 12)
    return false;
  value = std::stoll (text);
  return true;
}

} // namespace

Shard
parseShard (const std::string& text)
{
  const std::size_t slash = text.find ('/');
  long long i = 0, n = 0;
  if (slash == std::string::npos || !parseCount (text.substr (0, slash), i) || !parseCount (text.substr (slash + 1), n) ||
      n < 1 || n > 100000 || i < 1 || i > n)
    throw InputError ("-shard '" + text + "': expected i/n with 1 <= i <= n, e.g. -shard 2/8 for the second of 8 chunks "
                      "(i counts from 1; with a Slurm array --array=1-8 pass $SLURM_ARRAY_TASK_ID/8)");
  return Shard{static_cast<int> (i), static_cast<int> (n)};
}

ItemRange
parseFrameRange (const std::string& text, std::size_t total)
{
  const std::size_t colon = text.find (':');
  long long a = 0, b = static_cast<long long> (total);
  const std::string first = colon == std::string::npos ? std::string () : text.substr (0, colon);
  const std::string last = colon == std::string::npos ? std::string () : text.substr (colon + 1);
  if (colon == std::string::npos || (!first.empty () && !parseCount (first, a)) || (!last.empty () && !parseCount (last, b)))
    throw InputError ("-frames '" + text + "': expected a:b, the positions a (from 0, included) to b (excluded) in the "
                      "list of frames, e.g. -frames 0:100; a: runs to the end, :b starts at the first");
  const std::size_t begin = static_cast<std::size_t> (a);
  const std::size_t end = std::min (static_cast<std::size_t> (b), total);
  if (begin >= end)
    throw InputError ("-frames '" + text + "' selects no frame of the " + std::to_string (total) +
                      " given (positions 0 to " + std::to_string (total) + ", end excluded)");
  return ItemRange{begin, end};
}

ItemRange
shardOf (const ItemRange& range, const Shard& shard)
{
  const std::size_t n = range.size (), count = static_cast<std::size_t> (shard.count);
  const std::size_t k = static_cast<std::size_t> (shard.index - 1);
  const std::size_t base = n / count, extra = n % count;
  const std::size_t begin = range.begin + k * base + std::min (k, extra);
  return ItemRange{begin, begin + base + (k < extra ? 1 : 0)};
}

SequenceChunk
sequenceChunk (const ItemRange& range, const Shard& shard, std::size_t overlap)
{
  SequenceChunk c;
  c.kept = shardOf (range, shard);
  c.run_begin = c.kept.begin - std::min (overlap, c.kept.begin - range.begin);
  return c;
}

} // namespace tools
} // namespace autopose
