#pragma once

#include <pcl/exceptions.h>

#include <string>

namespace autopose {

/** \brief Thrown when an input (file, mesh, cloud, parameter) is unusable.
  * The message names the input, says what is wrong and what would be right.
  * \ingroup common
  */
class InputError : public pcl::PCLException
{
public:
  /** \brief Takes the complete message (input, what is wrong, what would be right); what () returns it as is. */
  explicit InputError (const std::string& message) : pcl::PCLException (message), message_ (message) {}
  /** The message alone (pcl::PCLException prefixes an empty location, ": "). */
  const char*
  what () const noexcept override
  {
    return message_.c_str ();
  }

private:
  std::string message_;
};

/** \brief Thrown when reading or writing a file fails. \ingroup common */
class FileError : public pcl::PCLException
{
public:
  /** \brief Takes the complete message (naming the file); what () returns it as is. */
  explicit FileError (const std::string& message) : pcl::PCLException (message), message_ (message) {}
  /** The message alone (pcl::PCLException prefixes an empty location, ": "). */
  const char*
  what () const noexcept override
  {
    return message_.c_str ();
  }

private:
  std::string message_;
};

} // namespace autopose
