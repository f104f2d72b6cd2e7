#pragma once
// Boost.Asio, included once for the daq sources. GCC's -Wnull-dereference fires inside Asio's
// scheduler after inlining (boost/asio/detail/impl/scheduler.ipp), which is not our code and
// which the system-header exemption does not cover for middle-end warnings; silence it there only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
#include <boost/asio/buffer.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/system/error_code.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
