# cmake -DIN=api/openapi.yaml -DOUT=openapi_document.cpp -P embed_openapi.cmake
# Writes a source that defines marionette::daemon::openapi_document() as the file's bytes (as
# numbers, so no text in the document can end a literal early).
file(READ ${IN} hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
# One line of the source per line of the document.
string(REPLACE "0x0a," "0x0a,\n    " bytes "${bytes}")
string(LENGTH "${hex}" hex_length)
math(EXPR length "${hex_length} / 2")
file(WRITE ${OUT}.tmp
  "// Generated from api/openapi.yaml by server/daemon/embed_openapi.cmake: do not edit.\n"
  "#include \"daemon/openapi_document.hpp\"\n\n"
  "namespace marionette::daemon {\n\n"
  "namespace {\nconst unsigned char openapi_yaml_bytes[${length} + 1] = {\n    ${bytes}0};\n}  // namespace\n\n"
  "std::string_view openapi_document() {\n"
  "  return {reinterpret_cast<const char*>(openapi_yaml_bytes), ${length}};\n}\n\n"
  "}  // namespace marionette::daemon\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
