#!/usr/bin/env bash
# Tether's DDS Security PKI, made with openssl only: an identity CA and a permissions CA, an
# identity certificate and key per participant, the governance document and one permissions
# document per participant, the documents signed by the permissions CA (S/MIME, -text, as Cyclone's
# access-control plugin requires). Idempotent: a file that exists is kept (delete the folder to
# start over); the signed documents are redone when their source or the CA is newer.
#   deploy/security/make-pki.sh [--out DIR] [--operators "operator_station operator_station_2"]
#                               [--days 3650] [--domains MIN-MAX] [--quiet]
# Layout under DIR (default <repo>/out/pki):
#   identity_ca.pem identity_ca_key.pem permissions_ca.pem permissions_ca_key.pem
#   governance.xml governance.p7s
#   <participant>/cert.pem key.pem permissions.xml permissions.p7s
# Participants: each operator station, robot_server, sim_robot. What each may do (topics
# tether/<robot>/<stream>; nothing else, default DENY; target and wrench carry the wire version,
# target_v2 and wrench_v2, protocol/streams.hpp):
#   operator station: publish target, control_request, estop; subscribe wrench, status, control
#   robot_server:     publish wrench, status, control, command; subscribe target, control_request, estop, state
#   sim_robot:        publish state; subscribe command
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$root/out/pki"
operators="operator_station"
days=3650
domains="0-230"
quiet=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --operators) operators="${2:?--operators needs names}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --domains) domains="${2:?--domains needs MIN-MAX}"; shift 2 ;;
    --quiet) quiet=1; shift ;;
    *) echo "make-pki.sh: unknown option '$1' (use --out DIR, --operators NAMES, --days N, --domains MIN-MAX, --quiet)" >&2
       exit 2 ;;
  esac
done
command -v openssl > /dev/null || { echo "make-pki.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }
dmin="${domains%-*}"
dmax="${domains#*-}"
for name in $operators; do
  [[ "$name" =~ ^[A-Za-z0-9_]+$ ]] || { echo "make-pki.sh: operator name '$name' must hold only letters, digits and '_'" >&2; exit 2; }
done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
umask 077

say() { [ "$quiet" = 1 ] || echo "make-pki.sh: $*"; }
org="/C=DE/O=Tether"

# ca <name> <common name>
ca() {
  if [ -f "$out/$1.pem" ] && [ -f "$out/$1_key.pem" ]; then
    say "kept   $out/$1.pem"
    return
  fi
  openssl ecparam -name prime256v1 -genkey -noout -out "$out/$1_key.pem" 2> /dev/null
  openssl req -x509 -new -key "$out/$1_key.pem" -sha256 -days "$days" -subj "$org/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$out/$1.pem" 2> /dev/null
  say "wrote  $out/$1.pem (and its key $out/$1_key.pem)"
}

# identity <participant>
identity() {
  local dir="$out/$1"
  mkdir -p "$dir"
  if [ -f "$dir/cert.pem" ] && [ -f "$dir/key.pem" ]; then
    say "kept   $dir/cert.pem"
    return
  fi
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2> /dev/null
  openssl req -new -key "$dir/key.pem" -subj "$org/CN=$1" -out "$dir/cert.csr" 2> /dev/null
  openssl x509 -req -in "$dir/cert.csr" -CA "$out/identity_ca.pem" -CAkey "$out/identity_ca_key.pem" \
    -CAcreateserial -sha256 -days "$days" -out "$dir/cert.pem" 2> /dev/null
  rm -f "$dir/cert.csr"
  say "wrote  $dir/cert.pem and $dir/key.pem (identity of $1, signed by the identity CA)"
}

# sign <source.xml> <signed.p7s>: redone when the source or the permissions CA is newer
sign() {
  if [ -f "$2" ] && [ "$2" -nt "$1" ] && [ "$2" -nt "$out/permissions_ca.pem" ]; then
    say "kept   $2"
    return
  fi
  openssl smime -sign -text -in "$1" -out "$2" -signer "$out/permissions_ca.pem" \
    -inkey "$out/permissions_ca_key.pem"
  say "wrote  $2 (signed by the permissions CA)"
}

# write_if_changed <file>: stdin to file when its content differs (keeps the mtime otherwise)
write_if_changed() {
  local tmp
  tmp="$(mktemp "$1.XXXXXX")"
  cat > "$tmp"
  if [ -f "$1" ] && cmp -s "$tmp" "$1"; then
    rm -f "$tmp"
  else
    mv "$tmp" "$1"
    chmod 644 "$1"
  fi
}

topics() {  # topics <stream>...
  echo "          <topics>"
  for s in "$@"; do echo "            <topic>tether/*/$s</topic>"; done
  echo "          </topics>"
}

# permissions <participant> "<published streams>" "<subscribed streams>"
permissions() {
  local dir="$out/$1" subject not_before not_after
  subject="$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
  not_before="$(date -u -d "$(openssl x509 -in "$dir/cert.pem" -noout -startdate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)"
  not_after="$(date -u -d "$(openssl x509 -in "$dir/cert.pem" -noout -enddate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)"
  {
    cat << EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Tether: what $1 may do (generated by deploy/security/make-pki.sh). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>$dmin</min><max>$dmax</max></id_range>
        </domains>
        <publish>
EOF
    # shellcheck disable=SC2086
    topics $2
    cat << EOF
        </publish>
        <subscribe>
EOF
    # shellcheck disable=SC2086
    topics $3
    cat << EOF
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } | write_if_changed "$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

ca identity_ca "Tether Identity CA"
ca permissions_ca "Tether Permissions CA"

# Discovery and liveliness encrypted; every tether/* topic access-controlled, payload encrypted,
# submessages signed with origin authentication (receiver-specific MACs: one reader cannot forge
# another writer's samples). Unauthenticated participants are not admitted.
write_if_changed "$out/governance.xml" << EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Tether's DDS Security governance (generated by deploy/security/make-pki.sh). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>$dmin</min><max>$dmax</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>tether/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$out/governance.xml" "$out/governance.p7s"

# The wire version (WIRE_VERSION in protocol/idl/tether.idl) is in these two streams' names
# (test_protocol_security_files checks them against the code's).
wire_version=2
target="target_v$wire_version"
wrench="wrench_v$wire_version"
for name in $operators; do
  identity "$name"
  permissions "$name" "$target control_request estop" "$wrench status control"
done
identity robot_server
permissions robot_server "$wrench status control command" "$target control_request estop state"
identity sim_robot
permissions sim_robot "state" "command"
chmod 644 "$out"/identity_ca.pem "$out"/permissions_ca.pem "$out"/*/cert.pem "$out"/*.p7s "$out"/*/*.p7s
say "PKI in $out: pass --secure --pki $out (participant names: $operators robot_server sim_robot)"
