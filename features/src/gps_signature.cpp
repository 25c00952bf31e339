#include <autopose/features/gps_signature.h>

namespace autopose {

namespace {
template <typename P>
std::ostream&
print (std::ostream& os, const P& p)
{
  os << "(";
  for (int i = 0; i < P::descriptorSize (); ++i)
    os << (i ? ", " : "") << p.gps[i];
  return os << ")";
}
} // namespace

std::ostream&
operator<< (std::ostream& os, const GPSSignature3& p)
{
  return print (os, p);
}

std::ostream&
operator<< (std::ostream& os, const GPSSignature16& p)
{
  return print (os, p);
}

} // namespace autopose
