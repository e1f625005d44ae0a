#!/bin/sh
# Fails when a module includes a header of a module above it. The order, lowest
# first: platform capture tracking synth render (render does not know synth).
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
check platform capture tracking synth render app fixtures
check capture tracking synth render app fixtures
check tracking synth render app fixtures
check synth render app fixtures
check render synth app fixtures
[ $status -eq 0 ] && echo "layering: ok"
exit $status
