# bash completion for ibvs: subcommands, their flags, config keys after
# --set / --vary, presets, estimator names and config files.
# Everything is asked of the ibvs being completed (its --help, the hidden
# `ibvs keys --names`, `ibvs estimators --names`, `ibvs init --list`), so the
# completion always matches the binary and the key tables validation uses.
# Installed by `cmake --install` as share/bash-completion/completions/ibvs;
# to try it from a checkout: source share/completion/ibvs.bash

_ibvs_subcommands() {
  "$1" --help 2>/dev/null | awk '/^Subcommands:/ { on = 1; next } on && /^  [a-z]/ { print $1 }'
}

_ibvs_flags() {
  "$1" "$2" --help 2>/dev/null | grep -oE -- '(^|[ ,])--?[a-zA-Z][a-zA-Z0-9-]*' | tr -d ' ,' | sort -u
}

# The values of a flag that --help lists as TYPE:{a,b,c} (CLI11's IsMember), one a line.
_ibvs_choices() {
  "$1" "$2" --help 2>/dev/null | grep -oE -- "(^|[ ,])$3 [A-Z]+:\{[^}]*\}" | sed 's/.*{//; s/}$//' | tr ',' '\n'
}

_ibvs() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]}
  local cmd=${COMP_WORDS[0]} sub="" i
  # The binary as typed (a path or a name on PATH), else whatever ibvs is on PATH.
  cmd=${cmd/#\~/$HOME}
  command -v "$cmd" >/dev/null 2>&1 || cmd=ibvs
  for ((i = 1; i < COMP_CWORD; i++)); do
    case ${COMP_WORDS[i]} in
      -*) ;;
      *) sub=${COMP_WORDS[i]}; break ;;
    esac
  done
  COMPREPLY=()
  if [[ -z $sub ]]; then
    COMPREPLY=($(compgen -W "$(_ibvs_subcommands "$cmd") --help --version" -- "$cur"))
    return 0
  fi
  case $prev in
    -s | --set | --vary)
      # Key paths with "=" appended; the value is the user's.
      compopt -o nospace 2>/dev/null
      COMPREPLY=($(compgen -S = -W "$("$cmd" keys --names 2>/dev/null)" -- "$cur"))
      return 0
      ;;
    -p | --preset)
      COMPREPLY=($(compgen -W "$("$cmd" init --list 2>/dev/null | cut -d' ' -f1)" -- "$cur"))
      return 0
      ;;
    -o | --out)
      compopt -o filenames 2>/dev/null
      COMPREPLY=($(compgen -d -- "$cur"))
      return 0
      ;;
    --speed | --trials | --threads | --trial | -n | -t | --x)
      return 0
      ;;
  esac
  if [[ $prev == --* ]]; then
    local choices
    choices=$(_ibvs_choices "$cmd" "$sub" "$prev")
    if [[ -n $choices ]]; then
      COMPREPLY=($(compgen -W "$choices" -- "$cur"))
      return 0
    fi
  fi
  if [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W "$(_ibvs_flags "$cmd" "$sub")" -- "$cur"))
    return 0
  fi
  case $sub in
    estimators)
      COMPREPLY=($(compgen -W "$("$cmd" estimators --names 2>/dev/null)" -- "$cur"))
      ;;
    keys) ;;
    plot)
      # A result folder.
      compopt -o filenames 2>/dev/null
      COMPREPLY=($(compgen -d -- "$cur"))
      ;;
    *)
      # Config files (and folders to descend into).
      compopt -o filenames 2>/dev/null
      COMPREPLY=($(compgen -f -X '!*.json' -- "$cur") $(compgen -d -- "$cur"))
      ;;
  esac
  return 0
}

complete -F _ibvs ibvs
