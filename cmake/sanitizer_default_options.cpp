// Linked into every executable of the sanitizer build (AUTOPOSE_SANITIZE=ON) only.
//
// Debian's PCL 1.13 is compiled as C++14, where Eigen's EIGEN_MAKE_ALIGNED_OPERATOR_NEW classes
// (pcl::PointCloud, ...) are allocated and freed with malloc/free. Our C++17 code allocates the
// same classes with the standard (over-aligned) operator new, and PCL may delete them with free:
// on glibc the two are the same allocator, but AddressSanitizer reports the pairing as
// alloc-dealloc-mismatch. Every other ASan check stays on.
extern "C" const char*
__asan_default_options ()
{
  return "alloc_dealloc_mismatch=0";
}
