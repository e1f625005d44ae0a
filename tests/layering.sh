#!/bin/sh
# Fails when a module includes a header of a module above it. The order, lowest
# first: platform capture tracking synth render live (render does not know synth;
# live knows every library module, none knows live, and app knows live).
top=${1:-.}
status=0
check() { # module, forbidden include prefixes...
	mod=$1; shift
	for up in "$@"; do
		hits=$(grep -rnE "#include [\"<]$up/" "$top/$mod" --include='*.h' --include='*.cpp' 2>/dev/null)
		if [ -n "$hits" ]; then
			echo "layering: $mod must not include $up/:"; echo "$hits"; status=1
		fi
	done
}
check platform capture tracking synth render live app fixtures
check capture tracking synth render live app fixtures
check tracking synth render live app fixtures
check synth render live app fixtures
check render synth live app fixtures
check live app fixtures
[ $status -eq 0 ] && echo "layering: ok"
exit $status
