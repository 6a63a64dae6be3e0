# Run with `cmake -DDIR=... -P harden_decoders.cmake` after lcm-gen: makes the generated C++
# decoders check every length and count they read before using it.
#
# LCM 1.3.1's generated decoders check that a string's length field fits in the bytes left but
# not that it is at least 1 (it counts the string's NUL), then call assign(ptr, length - 1):
# length 0 or negative throws std::length_error, and INT32_MIN wraps to INT32_MAX and copies
# 2 GB past the buffer (a crash no handler can catch). A variable-length array's count is
# used in resize() before any check, so a negative one throws and a huge one allocates
# gigabytes. Both checks are added here, once, for every type: a string is at least 1 byte and
# an array has at most as many elements as bytes are left (each element takes at least one).
#
# The generated members have no initialisers: `graspflow_msgs::header_t h;` leaves its numbers
# as whatever the stack held, and an array's count left so makes encode() walk past its vector.
# Every number (and fixed array of numbers) is given `{}` here, so a message made and not
# filled in is all zeros: a provenance with no stages, a count that matches its empty array.
file(GLOB headers "${DIR}/graspflow_msgs/*.hpp")
foreach(header ${headers})
  file(READ "${header}" text)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]+_len__) > maxlen - pos\\) return -1;"
         "if(\\1 < 1 || \\1 > maxlen - pos) return -1;" text "${text}")
  string(REGEX REPLACE "([ ]+)this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
         "\\1if(this->\\3 < 0 || this->\\3 > maxlen - pos) return -1;\n\\1this->\\2.resize(this->\\3);"
         text "${text}")
  string(REGEX REPLACE "\n(        (int8_t|int16_t|int32_t|int64_t|uint8_t|float|double) +[A-Za-z0-9_]+(\\[[0-9]+\\])*);"
         "\n\\1{};" text "${text}")
  file(WRITE "${header}" "${text}")
endforeach()
