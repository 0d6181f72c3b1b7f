# Headers live next to their sources in each floor (formats/show/show_loader.hpp beside
# show_loader.cpp), yet every include names its floor: "kr/formats/show/show_loader.hpp". A
# library makes its folder includable under such a prefix with
#
#   kr_public_headers(<target> <prefix> [<folder>])      e.g. kr_public_headers(kr_formats kr/formats)
#
# which links build/include/<target>/<prefix> to <folder> (default: the current source folder)
# and adds build/include/<target> to the target's PUBLIC (INTERFACE) include directories. Only
# targets that link <target> see the prefix, so the dependency direction of the house
# (cli → sim → firmware → formats → core, hal beside core) is enforced by target links: a file
# that includes a floor its library does not link fails to compile.
function(kr_public_headers target prefix)
    if(ARGC GREATER 2)
        set(folder ${ARGV2})
    else()
        set(folder ${CMAKE_CURRENT_SOURCE_DIR})
    endif()
    set(root ${CMAKE_BINARY_DIR}/include/${target})
    get_filename_component(parent ${root}/${prefix} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${folder} ${root}/${prefix} SYMBOLIC)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
        target_include_directories(${target} INTERFACE ${root})
    else()
        target_include_directories(${target} PUBLIC ${root})
    endif()
endfunction()
