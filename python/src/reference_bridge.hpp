#pragma once
// A reference written in Python, for the Simulator (reference_bindings.cpp).
#include <pybind11/pybind11.h>

#include <memory>

#include "multilift/reference/reference.hpp"

// Null for None; a TypeError for an object without evaluate(t, order).
std::shared_ptr<const multilift::Reference> python_reference(pybind11::object obj);
