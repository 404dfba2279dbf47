#!/usr/bin/env bash
# Tether's DDS Security PKI, made with openssl only: an identity CA and a permissions CA, an
# identity certificate and key per participant, the governance document and one permissions
# document per participant, the documents signed by the permissions CA (S/MIME, -text, as Cyclone's
# access-control plugin requires). Idempotent: a file that exists is kept (delete both folders to
# start over); the signed documents are redone when their source or the CA is newer.
#   deploy/security/make-pki.sh [--out DIR] [--ca-dir CA_DIR] [--operators "operator_station ..."]
#                               [--safety-officers "safety_officer ..."]
#                               [--estop-by "operators safety_officers"] [--days 3650]
#                               [--domains MIN-MAX] [--quiet]
# Two folders, never one inside the other:
#   DIR (default <repo>/out/pki), what the participants are given (robot, stations):
#     identity_ca.pem permissions_ca.pem governance.xml governance.p7s
#     <participant>/cert.pem key.pem permissions.xml permissions.p7s
#   CA_DIR (default DIR-ca-private beside it, e.g. out/pki-ca-private), the CAs' private keys:
#     identity_ca_key.pem permissions_ca_key.pem (and copies of the two CA certificates, serials)
#   Whoever holds CA_DIR can grant any identity any topic: keep it on the computer that makes the
#   PKI (offline), never on the robot or a station. Every participant refuses at start a folder
#   that holds a CA key (protocol/security.cpp). A DIR of the old layout (CA keys inside it) has
#   them moved to CA_DIR.
# Participants: each operator station, each safety officer, robot_server, sim_robot, tether_bridge.
# What each may do (topics tether/<robot>/<stream>; nothing else, default DENY; target and wrench
# carry the wire version, target_v4 and wrench_v4, protocol/streams.hpp):
#   operator station: publish target, control_request, operator_rendered (and estop if --estop-by
#                     has operators); subscribe wrench, status, control
#   safety officer:   publish estop (if --estop-by has safety_officers); subscribe status, control
#   robot_server:     publish wrench, status, control, command, observed;
#                     subscribe target, control_request, estop, state, joints (the only e-stop
#                     reader of those that act on it)
#   sim_robot:        publish state, joints; subscribe command
#   tether_bridge:    publish nothing; subscribe observed, operator_rendered, status, wrench,
#                     control, state, target, estop (what it shows)
# Who may stop (--estop-by, default "operators safety_officers"): the roles whose e-stops the robot
# takes; "safety_officers" leaves operators without, "none" leaves only the robot's own console
# (robot_server's process, no permission needed). Others cannot even match the e-stop reader.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$root/out/pki"
cadir=""
operators="operator_station"
officers="safety_officer"
estop_by="operators safety_officers"
days=3650
domains="0-230"
quiet=0
die() { echo "make-pki.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --ca-dir) cadir="${2:?--ca-dir needs a folder}"; shift 2 ;;
    --operators) operators="${2:?--operators needs names}"; shift 2 ;;
    --safety-officers) officers="${2?--safety-officers needs names}"; shift 2 ;;
    --estop-by) estop_by="${2:?--estop-by needs roles: operators, safety_officers or none}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --domains) domains="${2:?--domains needs MIN-MAX}"; shift 2 ;;
    --quiet) quiet=1; shift ;;
    *) die "unknown option '$1' (use --out DIR, --ca-dir DIR, --operators NAMES, --safety-officers NAMES, --estop-by ROLES, --days N, --domains MIN-MAX, --quiet)" ;;
  esac
done
command -v openssl > /dev/null || { echo "make-pki.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }
dmin="${domains%-*}"
dmax="${domains#*-}"
for name in $operators $officers; do
  [[ "$name" =~ ^[A-Za-z0-9_]+$ ]] || die "participant name '$name' must hold only letters, digits and '_'"
  case "$name" in robot_server | sim_robot) die "'$name' is a participant of its own, not an operator or safety officer" ;; esac
done
operators_stop=0
officers_stop=0
for role in $estop_by; do
  case "$role" in
    operators) operators_stop=1 ;;
    safety_officers) officers_stop=1 ;;
    none) ;;
    *) die "--estop-by: unknown role '$role' (operators, safety_officers or none)" ;;
  esac
done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
[ -n "$cadir" ] || cadir="$out-ca-private"
cadir="$(realpath -m "$cadir")"
case "$cadir/" in
  "$out/"*) die "the CA folder $cadir is inside $out, which the participants are given: put it beside (--ca-dir)" ;;
esac
umask 077
mkdir -p "$cadir"
chmod 700 "$cadir"

say() { [ "$quiet" = 1 ] || echo "make-pki.sh: $*"; }
org="/C=DE/O=Tether"

# pubkey <pem> <cert|key>: the public key of a certificate or a private key, as PEM
pubkey() {
  if [ "$2" = cert ]; then openssl x509 -in "$1" -noout -pubkey 2> /dev/null; else openssl pkey -in "$1" -pubout 2> /dev/null; fi
}

# migrate <name>: a CA key of the old layout (inside $out) moves to $cadir
migrate() {
  local old="$out/$1_key.pem" new="$cadir/$1_key.pem"
  if [ -f "$old" ]; then
    if [ ! -f "$new" ]; then
      mv "$old" "$new"
      echo "make-pki.sh: moved $old to $new (CA keys no longer go in the participants' folder)" >&2
    elif cmp -s "$old" "$new"; then
      rm -f "$old"
      echo "make-pki.sh: removed $old (a copy of $new)" >&2
    else
      die "$old and $new are two different CA keys: keep the one that signed $out/$1.pem in $cadir and delete the other"
    fi
  fi
  if [ -f "$out/$1.srl" ]; then
    [ -f "$cadir/$1.srl" ] || mv "$out/$1.srl" "$cadir/$1.srl"
    rm -f "$out/$1.srl"
  fi
}

# ca <name> <common name>: key in $cadir, certificate in $out (and a copy in $cadir)
ca() {
  local key="$cadir/$1_key.pem" cert="$out/$1.pem"
  if [ -f "$key" ]; then
    if [ ! -f "$cert" ]; then
      [ -f "$cadir/$1.pem" ] || die "$key has no certificate ($cert, $cadir/$1.pem): delete both folders to start over"
      cp "$cadir/$1.pem" "$cert"
    fi
    [ "$(pubkey "$cert" cert)" = "$(pubkey "$key" key)" ] ||
      die "$key is not the key of $cert: give the right --ca-dir, or delete both folders to start over"
    [ -f "$cadir/$1.pem" ] || cp "$cert" "$cadir/$1.pem"
    say "kept   $cert (its key in $cadir)"
    return
  fi
  [ ! -f "$cert" ] ||
    die "$cert exists but its key is not in $cadir: give --ca-dir where it is, or delete $out to start over"
  openssl ecparam -name prime256v1 -genkey -noout -out "$key" 2> /dev/null
  openssl req -x509 -new -key "$key" -sha256 -days "$days" -subj "$org/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$cert" 2> /dev/null
  cp "$cert" "$cadir/$1.pem"
  say "wrote  $cert (its key $key)"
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
  openssl x509 -req -in "$dir/cert.csr" -CA "$out/identity_ca.pem" -CAkey "$cadir/identity_ca_key.pem" \
    -CAserial "$cadir/identity_ca.srl" -CAcreateserial -sha256 -days "$days" -out "$dir/cert.pem" 2> /dev/null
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
    -inkey "$cadir/permissions_ca_key.pem"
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
EOF
    # shellcheck disable=SC2086
    [ -z "$2" ] || { echo "        <publish>"; topics $2; echo "        </publish>"; }
    # shellcheck disable=SC2086
    [ -z "$3" ] || { echo "        <subscribe>"; topics $3; echo "        </subscribe>"; }
    cat << EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } | write_if_changed "$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

migrate identity_ca
migrate permissions_ca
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
wire_version=4
target="target_v$wire_version"
wrench="wrench_v$wire_version"
operator_estop=""
[ "$operators_stop" = 0 ] || operator_estop="estop"
officer_estop=""
[ "$officers_stop" = 0 ] || officer_estop="estop"
for name in $operators; do
  identity "$name"
  permissions "$name" "$target control_request operator_rendered $operator_estop" "$wrench status control"
done
for name in $officers; do
  identity "$name"
  permissions "$name" "$officer_estop" "status control"
done
identity robot_server
permissions robot_server "$wrench status control command observed" "$target control_request estop state joints"
identity sim_robot
permissions sim_robot "state joints" "command"
# The bridge watches: it reads what it shows and writes nothing.
identity tether_bridge
permissions tether_bridge "" "observed operator_rendered status $wrench control state $target estop"
chmod 644 "$out"/identity_ca.pem "$out"/permissions_ca.pem "$out"/*/cert.pem "$out"/*.p7s "$out"/*/*.p7s
stoppers="$([ "$operators_stop" = 0 ] || echo -n "$operators ")$([ "$officers_stop" = 0 ] || echo -n "$officers ")"
say "PKI in $out: pass --secure --pki $out (participant names: $operators $officers robot_server sim_robot tether_bridge; e-stops taken from: ${stoppers}and the robot's own console)"
if [ "$quiet" = 0 ]; then
  echo "make-pki.sh: WARNING: the CA private keys are in $cadir: keep that folder off the robot and the operator and officer stations (whoever holds it can grant anyone any topic); give each computer $out only (it refuses to start with a CA key in it)" >&2
fi
