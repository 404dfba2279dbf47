<?xml version="1.0" encoding="UTF-8"?>
<!--
  Tether's Cyclone DDS configuration with DDS Security: deploy/cyclonedds.xml plus Domain/Security.
  A template: the TETHER_* placeholders are replaced by file: URIs of one participant's PKI files
  (tether::secureDdsConfig, protocol/security.hpp), e.g. for ddsperf or dds_create_domain. Tether's
  own executables do not need it: with security on (config `security: {enabled: on, ...}` or
  `--secure --pki DIR`) they pass the same files as participant QoS properties and keep
  deploy/cyclonedds.xml. Make the PKI with deploy/security/make-pki.sh. The plugins load by their
  plain names from Debian's libddsc0debian; URIs must be absolute file: URIs.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="localhost"/>
      </Peers>
    </Discovery>
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>${TETHER_IDENTITY_CA}</IdentityCA>
        <IdentityCertificate>${TETHER_CERTIFICATE}</IdentityCertificate>
        <PrivateKey>${TETHER_PRIVATE_KEY}</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>${TETHER_PERMISSIONS_CA}</PermissionsCA>
        <Governance>${TETHER_GOVERNANCE}</Governance>
        <Permissions>${TETHER_PERMISSIONS}</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
