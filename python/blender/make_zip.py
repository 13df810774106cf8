"""Packs the Blender add-on: make_zip.py OUT.zip ADDON_DIR PACKAGE_DIR LIB... writes OUT.zip with
vdbnoise_blender/ (ADDON_DIR's files), the built vdbnoise package (PACKAGE_DIR) as
vdbnoise_blender/vdbnoise/, and the libraries LIB beside its compiled module (it finds them
through its $ORIGIN run path)."""

import os
import sys
import zipfile


def main():
    out, addon, package, *libraries = sys.argv[1:]
    entries = []
    for folder, prefix in ((addon, "vdbnoise_blender"), (package, "vdbnoise_blender/vdbnoise")):
        for root, dirs, files in os.walk(folder):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for name in sorted(files):
                path = os.path.join(root, name)
                entries.append((path, prefix + "/" + os.path.relpath(path, folder)))
    for library in libraries:
        entries.append((library, "vdbnoise_blender/vdbnoise/" + os.path.basename(library)))
    tmp = out + ".tmp"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for path, name in entries:
            z.write(path, name)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
