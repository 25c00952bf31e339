#pragma once

#include <functional>

namespace autopose {

/** \brief Runs a tool's body and turns every exception it lets out into one sentence for a person
  * on stderr and exit code 1, so that no tool ends in "terminate called" or prints only
  * "std::bad_alloc": InputError and FileError print their message (they name the input);
  * std::bad_alloc and std::length_error say that an input or option asks for more memory than the
  * machine has; anything else is reported as an internal error with its text. Every tool's main is
  * "return autopose::runToolMain (argc, argv, run);".
  * \param[in] body the tool (its former main); its return value is returned as is
  * \return body's exit code, or 1 when it threw */
int
runToolMain (int argc, char** argv, const std::function<int (int, char**)>& body);

} // namespace autopose
